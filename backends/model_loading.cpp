#include "backends/model_loading.h"

#include "host/core/checkpoint.h"
#include "host/match/default_model.h"
#include "host/match/match_filters.h"

namespace oanet::backends {

LoadedModel load_model(const std::optional<std::string>& checkpoint, const DeviceChoice& device,
                       int use_ratio, int use_mutual) {
  check_device_choice(device);
  LoadedModel m;
  m.checkpoint = resolve_checkpoint(checkpoint);
  const Checkpoint loaded = load_checkpoint(m.checkpoint);
  m.step = loaded.global_step;
  m.filters = match_filters(loaded, use_ratio, use_mutual, m.checkpoint);
  BackendSelection selection = make_backend(device, loaded.config);
  selection.backend->set_state(loaded.state);
  m.backend = std::move(selection.backend);
  m.device = selection.note;
  return m;
}

}  // namespace oanet::backends
