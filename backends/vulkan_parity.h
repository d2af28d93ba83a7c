// A parity fixture's run on the Vulkan network (through the ModelBackend interface, as
// reference::run_backend_parity does for any backend), plus the stage-0 training-mode activations,
// which the Vulkan network exposes: what `oanet check-parity --device vulkan` and the parity tests
// compare with the fixture.
#pragma once
#include "host/reference/parity.h"
#include "layers/precision.h"
#include "layers/vulkan_backend.h"

namespace oanet::backends {

// On |backend|, built for fixture.config.
reference::ParityRun run_vulkan_parity(layers::VulkanBackend& backend,
                                       const reference::ParityFixture& fixture);

// On a backend of its own in |precision|, on the device OANET_DEVICE selects. Throws
// rt::DeviceUnavailable when there is no Vulkan device.
reference::ParityRun run_vulkan_parity(const reference::ParityFixture& fixture,
                                       layers::Precision precision);

}  // namespace oanet::backends
