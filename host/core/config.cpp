#include "host/core/config.h"

#include "host/core/error.h"

namespace oanet {

void ModelConfig::validate() const {
  OANET_CHECK(net_channels > 0, "net_channels must be positive, got ", net_channels);
  OANET_CHECK(clusters > 0, "clusters must be positive, got ", clusters);
  OANET_CHECK(iter_num >= 0, "iter_num must be >= 0, got ", iter_num);
  OANET_CHECK(side_channels >= 0 && side_channels <= 2, "side_channels must be 0, 1 or 2, got ",
              side_channels);
  OANET_CHECK(depth_per_stage() >= 2,
              "net_depth / (iter_num + 1) must be at least 2, got net_depth ", net_depth,
              " with iter_num ", iter_num);
}

}  // namespace oanet
