#include "runtime/kernel.h"

#include "runtime/errors.h"

namespace oanet::rt {

const ShaderModule& shader_module(const shaders::Kernel& kernel, Features features) {
  const ShaderModule* module = shaders::find_module(kernel, features);
  OANET_CHECK(module != nullptr, "kernel ", kernel.stem, " has no module ",
              shaders::module_name(kernel, features),
              " in this binary (shaders/variants.txt lists the variants; those marked testing are "
              "built into the test binaries only)");
  return *module;
}

}  // namespace oanet::rt
