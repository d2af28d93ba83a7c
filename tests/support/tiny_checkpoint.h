// A checkpoint of an untrained, tiny OANet (C = 8, K = 4, depth 4), written in the test: what the
// match tests run. |use_ratio| / |use_mutual| ≥ 0 are stored as `oanet train` stores them;
// |fundamental|: a fundamental-mode model (ModelConfig::use_fundamental).
#pragma once
#include <string>

#include "host/core/checkpoint.h"
#include "host/train/parameter_init.h"

namespace oanet::test {

inline void write_tiny_checkpoint(const std::string& path, int side_channels = 0,
                                  int use_ratio = -1, int use_mutual = -1,
                                  bool fundamental = false) {
  Checkpoint c;
  c.config.net_channels = 8;
  c.config.clusters = 4;
  c.config.net_depth = 4;
  c.config.side_channels = side_channels;
  c.config.use_fundamental = fundamental;
  c.state = initial_model_state(c.config, 5);
  if (use_ratio >= 0) c.metadata.numbers["use_ratio"] = use_ratio;
  if (use_mutual >= 0) c.metadata.numbers["use_mutual"] = use_mutual;
  save_checkpoint(path, c);
}

}  // namespace oanet::test
