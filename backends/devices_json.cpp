#include "backends/devices_json.h"

#include <cstdarg>
#include <cstdio>
#include <cstdlib>

#include "host/core/json_text.h"
#include "runtime/instance.h"
#include "runtime/matmul_tuning_cache.h"

namespace oanet::backends {
namespace {

// printf onto the end of |out|.
__attribute__((format(printf, 2, 3))) void appendf(std::string& out, const char* format, ...) {
  va_list args, copy;
  va_start(args, format);
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  const std::size_t at = out.size();
  out.resize(at + static_cast<std::size_t>(n) + 1);
  std::vsnprintf(out.data() + at, static_cast<std::size_t>(n) + 1, format, args);
  out.resize(at + static_cast<std::size_t>(n));
  va_end(args);
}

// The cached matmul choice of |d| as JSON: its description, or null.
std::string json_tuned_matmul(const rt::DeviceInfo& d) {
  const std::optional<rt::MatmulTuning> t =
      rt::read_matmul_tuning(rt::matmul_tuning_cache_path(), d);
  return t ? json_string(t->overall.describe()) : "null";
}

}  // namespace

std::string cooperative_shape(const rt::DeviceInfo& d) {
  const rt::DeviceInfo::FragmentShape& f = d.cooperative_matrix;
  if (!d.supports_cooperative_matrix()) return "";
  return std::to_string(f.m) + "x" + std::to_string(f.n) + "x" + std::to_string(f.k);
}

std::string devices_json(const std::vector<rt::DeviceInfo>& devices, std::size_t selected,
                         bool validation) {
  std::string out;
  appendf(out,
          "{\"selected\": %zu, \"validation_layer\": %s, \"matmul_tuning_cache\": %s, "
          "\"devices\": [",
          selected, validation ? "true" : "false",
          json_string(rt::matmul_tuning_cache_path()).c_str());
  for (std::size_t i = 0; i < devices.size(); ++i) {
    const rt::DeviceInfo& d = devices[i];
    appendf(out,
            "%s\n  {\"index\": %u, \"name\": %s, \"type\": %s, \"driver\": %s, "
            "\"driver_info\": %s, \"api_version\": %s, \"subgroup_size\": %u, "
            "\"max_shared_memory_bytes\": %u, \"max_workgroup_size\": [%u, %u, %u], "
            "\"max_workgroup_invocations\": %u, \"max_workgroup_count\": [%u, %u, %u], "
            "\"max_push_constants_bytes\": %u, \"max_storage_buffer_range\": %u, "
            "\"max_texel_buffer_quads\": %u, \"precision_half\": %s, "
            "\"cooperative_matrix\": %s, "
            "\"push_descriptors\": %s, \"timestamps\": %s, "
            "\"matmul_tuned\": %s, "
            "\"heaps\": [",
            i ? "," : "", d.index, json_string(d.name).c_str(),
            json_string(rt::device_type_name(d.type)).c_str(), json_string(d.driver_name).c_str(),
            json_string(d.driver_info).c_str(),
            json_string(rt::api_version_string(d.api_version)).c_str(), d.subgroup_size,
            d.max_shared_memory_bytes, d.max_workgroup_size[0], d.max_workgroup_size[1],
            d.max_workgroup_size[2], d.max_workgroup_invocations, d.max_workgroup_count[0],
            d.max_workgroup_count[1], d.max_workgroup_count[2], d.max_push_constants_bytes,
            d.max_storage_buffer_range, d.max_texel_buffer_elements,
            d.supports_float16() ? "true" : "false",
            d.supports_cooperative_matrix() ? json_string(cooperative_shape(d)).c_str() : "null",
            d.push_descriptors ? "true" : "false", d.timestamp_period_ns > 0 ? "true" : "false",
            json_tuned_matmul(d).c_str());
    for (std::size_t h = 0; h < d.heaps.size(); ++h)
      appendf(out, "%s{\"size_bytes\": %llu, \"device_local\": %s}", h ? ", " : "",
              static_cast<unsigned long long>(d.heaps[h].size_bytes),
              d.heaps[h].device_local ? "true" : "false");
    out += "]}";
  }
  out += "\n]}\n";
  return out;
}

std::string devices_json() {
  const auto devices = rt::list_devices();
  const char* selector = std::getenv("OANET_DEVICE");
  return devices_json(devices, rt::select_device(devices, selector ? selector : ""),
                      rt::validation_layer_installed());
}

}  // namespace oanet::backends
