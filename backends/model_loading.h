// A checkpoint loaded to match with, as `oanet match`, `oanet eval` and oanet::Matcher run it: the
// checkpoint resolve_checkpoint picks, on the backend make_backend gives (backend_factory.h), with
// the use_ratio/use_mutual its config needs.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "backends/backend_factory.h"
#include "host/core/model_api.h"
#include "host/data/dataset.h"

namespace oanet::backends {

struct LoadedModel {
  std::string checkpoint;  // the path it was loaded from
  std::int64_t step = 0;   // its global_step
  std::unique_ptr<ModelBackend> backend;
  std::string device;   // what runs it (make_backend's note)
  DataOptions filters;  // what the model's side channels need
};

// |use_ratio|, |use_mutual|: as given, or kFromCheckpoint (host/match/match_filters.h). |device| is
// checked before the checkpoint is read (check_device_choice).
LoadedModel load_model(const std::optional<std::string>& checkpoint, const DeviceChoice& device,
                       int use_ratio, int use_mutual);

}  // namespace oanet::backends
