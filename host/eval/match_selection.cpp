#include "host/eval/match_selection.h"

#include "base/error.h"

namespace oanet {

std::vector<bool> ransac_selection(const std::vector<double>& logits, double threshold) {
  std::vector<bool> selection(logits.size());
  for (std::size_t i = 0; i < logits.size(); ++i) selection[i] = logits[i] >= threshold;
  return selection;
}

void apply_ratio_test(std::vector<bool>& selection, const std::vector<float>& ratios,
                      double ratio_threshold) {
  OANET_CHECK(selection.size() == ratios.size(), "ratio test: ", ratios.size(), " ratios for ",
              selection.size(), " matches");
  const auto passes = static_cast<float>(ratio_threshold);
  for (std::size_t i = 0; i < selection.size(); ++i)
    selection[i] = selection[i] && ratios[i] < passes;
}

}  // namespace oanet
