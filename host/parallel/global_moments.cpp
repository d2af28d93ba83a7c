#include "host/parallel/global_moments.h"

#include <vector>

namespace oanet::parallel {

void make_moments_global(Communicator& ranks, std::span<double> mean, std::span<double> var,
                         std::string_view what) {
  OANET_CHECK(mean.size() == var.size(), "make_moments_global: ", mean.size(), " means and ",
              var.size(), " variances");
  const std::size_t channels = mean.size();
  std::vector<double> mine(mean.begin(), mean.end());
  mine.insert(mine.end(), var.begin(), var.end());
  const std::vector<double> all = ranks.allgather(mine, what);  // rank r: means, then variances
  const int r_count = ranks.size();
  for (std::size_t g = 0; g < channels; ++g) {
    double mu = 0;
    for (int r = 0; r < r_count; ++r) mu += all[2 * channels * r + g];
    mu /= r_count;
    double v = 0;
    for (int r = 0; r < r_count; ++r) {
      const double d = all[2 * channels * r + g] - mu;
      v += all[2 * channels * r + channels + g] + d * d;
    }
    mean[g] = mu;
    var[g] = v / r_count;
  }
}

}  // namespace oanet::parallel
