// The Vulkan devices of this machine, for choosing MatcherOptions::device and OANET_DEVICE.
#pragma once
#include <string>

#include "oanet/matcher.h"

namespace oanet {

// The JSON document `oanet devices --json` prints: "selected" (the index OANET_DEVICE or the
// type preference picks), "validation_layer", "matmul_tuning_cache" and "devices", one object
// per device (name, type, driver, limits, float16 and cooperative-matrix support, heaps, cached
// matmul tuning). Throws MatcherDeviceError where no Vulkan device is usable, saying what is
// missing.
std::string devices_json();

}  // namespace oanet
