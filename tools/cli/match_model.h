// The model `oanet match` and `oanet eval` run: the checkpoint resolve_checkpoint picks, on
// --device with --precision (tools/cli/backend_factory.h), with the use_ratio/use_mutual its
// config needs.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "host/core/model_api.h"
#include "host/data/dataset.h"
#include "tools/cli/backend_factory.h"

namespace oanet::cli {

struct MatchModel {
  std::string checkpoint;  // the path it was loaded from
  std::int64_t step = 0;   // its global_step
  std::unique_ptr<ModelBackend> backend;
  std::string device;   // what runs it (backend_factory's note)
  DataOptions filters;  // what the model's side channels need
};

// |use_ratio|, |use_mutual|: as given, or kFromCheckpoint (host/match/match_filters.h).
MatchModel open_match_model(const std::optional<std::string>& checkpoint,
                            const DeviceChoice& device, int use_ratio, int use_mutual);

}  // namespace oanet::cli
