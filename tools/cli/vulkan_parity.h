// `oanet check-parity --device vulkan`: the fixture's run on the Vulkan network (through the
// ModelBackend interface, as reference::run_backend_parity does for any backend), plus the
// stage-0 training-mode activations, which the Vulkan network exposes.
#pragma once
#include "host/reference/parity.h"
#include "layers/precision.h"

namespace oanet::cli {

// Throws rt::DeviceUnavailable when there is no Vulkan device.
reference::ParityRun run_vulkan_parity(const reference::ParityFixture& fixture,
                                       layers::Precision precision);

}  // namespace oanet::cli
