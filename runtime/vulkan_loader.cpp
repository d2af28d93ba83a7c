// Opens the Vulkan loader at run time so that binaries start (and the CPU path works) on machines
// without it. The loader exports every core entry point as a trampoline valid for any instance and
// device, so one process-wide table suffices.
#include <dlfcn.h>

#include <mutex>

#include "runtime/errors.h"
#include "runtime/vulkan_api.h"

#define OANET_DEFINE_VULKAN_FUNCTION(name) PFN_##name name = nullptr;
PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr = nullptr;
OANET_VULKAN_FUNCTIONS(OANET_DEFINE_VULKAN_FUNCTION)
#undef OANET_DEFINE_VULKAN_FUNCTION

namespace oanet::rt {
namespace {

void load_all(void* library) {
#define OANET_LOAD_VULKAN_FUNCTION(name)                                         \
  name = reinterpret_cast<PFN_##name>(dlsym(library, #name));                    \
  if (!name)                                                                     \
    throw DeviceUnavailable("the Vulkan loader libvulkan.so.1 has no entry point " #name \
                            "; install a Vulkan 1.1+ loader (Debian package libvulkan1)");
  OANET_LOAD_VULKAN_FUNCTION(vkGetInstanceProcAddr)
  OANET_VULKAN_FUNCTIONS(OANET_LOAD_VULKAN_FUNCTION)
#undef OANET_LOAD_VULKAN_FUNCTION
}

}  // namespace

void load_vulkan() {
  static std::once_flag once;
  static std::string failure;
  std::call_once(once, [] {
    void* library = dlopen("libvulkan.so.1", RTLD_NOW | RTLD_LOCAL);
    if (!library) {
      failure = "no Vulkan loader (libvulkan.so.1 could not be opened: " + std::string(dlerror()) +
                "); install the Debian packages libvulkan1 and mesa-vulkan-drivers";
      return;
    }
    try {
      load_all(library);
    } catch (const DeviceUnavailable& e) {
      failure = e.what();
    }
  });
  if (!failure.empty()) throw DeviceUnavailable(failure);
}

}  // namespace oanet::rt
