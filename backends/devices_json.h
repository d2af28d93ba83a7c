// The document `oanet devices --json` prints, also what oanet::devices_json() returns (the Python
// module's oanet_vk.devices()): one definition of every field.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "runtime/device_info.h"

namespace oanet::backends {

// The cooperative-matrix fragment shape of |d| ("16x16x16"), or "" where it has none.
std::string cooperative_shape(const rt::DeviceInfo& d);

// {"selected": index, "validation_layer": bool, "matmul_tuning_cache": path, "devices": [...]},
// one object per device with its limits, features, heaps and cached matmul tuning.
std::string devices_json(const std::vector<rt::DeviceInfo>& devices, std::size_t selected,
                         bool validation);

// The same for the devices of this machine, and the one OANET_DEVICE (or the type preference)
// selects. Throws rt::DeviceUnavailable without a usable Vulkan.
std::string devices_json();

}  // namespace oanet::backends
