// `oanet devices`: every Vulkan device with the limits the runtime sizes kernels by, and which one
// OANET_DEVICE (or the type preference) selects.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "backends/devices_json.h"
#include "runtime/device_info.h"
#include "runtime/instance.h"
#include "runtime/matmul_tuning_cache.h"
#include "tools/cli/args.h"
#include "tools/cli/commands.h"

namespace oanet::cli {
namespace {

// The cached matmul choice of |d| (runtime/matmul_tuning_cache.h), or what to do about none.
std::string tuned_matmul(const rt::DeviceInfo& d) {
  const std::optional<rt::MatmulTuning> t =
      rt::read_matmul_tuning(rt::matmul_tuning_cache_path(), d);
  return t ? t->overall.describe() : "not tuned yet (the first run tunes; oanet tune re-measures)";
}

// Whether |d| runs --precision half, or what it lacks.
std::string half_support(const rt::DeviceInfo& d) {
  return d.supports_float16() ? "yes (--precision half)" : "no (lacks " + d.float16_missing() + ")";
}

void print_text(const std::vector<rt::DeviceInfo>& devices, std::size_t selected, bool validation) {
  for (const rt::DeviceInfo& d : devices) {
    std::printf("%s%u: %s\n", d.index == selected ? "* " : "  ", d.index, d.name.c_str());
    std::printf("     type                %s\n", rt::device_type_name(d.type));
    std::printf("     driver              %s (%s)\n", d.driver_name.c_str(), d.driver_info.c_str());
    std::printf("     Vulkan API          %s\n", rt::api_version_string(d.api_version).c_str());
    std::printf("     subgroup size       %u\n", d.subgroup_size);
    std::printf("     shared memory       %u bytes\n", d.max_shared_memory_bytes);
    std::printf("     workgroup size      %u x %u x %u, %u invocations\n", d.max_workgroup_size[0],
                d.max_workgroup_size[1], d.max_workgroup_size[2], d.max_workgroup_invocations);
    std::printf("     workgroup count     %u x %u x %u\n", d.max_workgroup_count[0],
                d.max_workgroup_count[1], d.max_workgroup_count[2]);
    std::printf("     push constants      %u bytes\n", d.max_push_constants_bytes);
    std::printf("     storage binding     %u bytes max\n", d.max_storage_buffer_range);
    if (d.max_texel_buffer_elements > 0)
      std::printf("     texel buffers       RGBA32F, %u quads max\n", d.max_texel_buffer_elements);
    else
      std::printf("     texel buffers       none (RGBA32F cannot be read as a texel buffer)\n");
    std::printf("     float16 maps        %s\n", half_support(d).c_str());
    std::printf("     cooperative matrix  %s\n",
                d.supports_cooperative_matrix()
                    ? ("VK_NV, float16 fragments " + backends::cooperative_shape(d)).c_str()
                    : "no (VK_NV_cooperative_matrix)");
    std::printf("     push descriptors    %s\n", d.push_descriptors ? "yes" : "no");
    std::printf("     timestamps          %s\n", d.timestamp_period_ns > 0 ? "yes" : "no");
    for (std::size_t h = 0; h < d.heaps.size(); ++h)
      std::printf("     memory heap %zu       %llu MiB%s\n", h,
                  static_cast<unsigned long long>(d.heaps[h].size_bytes >> 20),
                  d.heaps[h].device_local ? ", device-local" : "");
    std::printf("     matmul (tuned)      %s\n", tuned_matmul(d).c_str());
  }
  std::printf("\nmatmul tuning cache: %s\n", rt::matmul_tuning_cache_path().c_str());
  std::printf("* selected (OANET_DEVICE=<index|name> overrides); validation layer: %s\n",
              validation ? "installed" : "not installed (Debian package vulkan-validationlayers)");
}

}  // namespace

int cmd_devices(const Args& args) {
  CLI::App app("List every Vulkan device with its limits and memory heaps.", "oanet devices");
  configure_command(app);
  bool json = false;
  add_flag(app, "json", json, "print JSON instead of text");
  if (!parse_command_line(app, args)) return kExitOk;
  const auto devices = rt::list_devices();  // throws DeviceUnavailable: exit code 4
  const char* selector = std::getenv("OANET_DEVICE");
  const std::size_t selected = rt::select_device(devices, selector ? selector : "");
  const bool validation = rt::validation_layer_installed();
  if (json) {
    std::fputs(backends::devices_json(devices, selected, validation).c_str(), stdout);
  } else {
    print_text(devices, selected, validation);
  }
  return kExitOk;
}

}  // namespace oanet::cli
