#include "shaders/kernel_table.h"

#include <algorithm>
#include <cstring>
#include <vector>

namespace oanet::shaders {
namespace {

std::vector<const Kernel*>& added() {
  static std::vector<const Kernel*> kernels;
  return kernels;
}

const ShaderModule* find_in(const Kernel& kernel, Features features) {
  for (const Variant& v : kernel.variants)
    if (v.features == features) return v.module;
  return nullptr;
}

}  // namespace

std::string module_name(const Kernel& kernel, Features features) {
  std::string name = kernel.stem;
  for (Feature f : kernel.order)
    if (features.has(f)) {
      name += '_';
      name += kFeatureNames[static_cast<std::size_t>(f)];
      features = features.with(f, false);
    }
  for (std::size_t i = 0; i < kFeatureCount; ++i)  // undeclared ones, to be refused legibly
    if (features.has(static_cast<Feature>(i))) name = name + '_' + kFeatureNames[i];
  return name;
}

const ShaderModule* find_module(const Kernel& kernel, Features features) {
  if (const ShaderModule* m = find_in(kernel, features)) return m;
  for (const Kernel* extra : added())
    if (std::strcmp(extra->stem, kernel.stem) == 0)
      if (const ShaderModule* m = find_in(*extra, features)) return m;
  return nullptr;
}

void add_variants(const Kernel& extra) {
  if (std::find(added().begin(), added().end(), &extra) == added().end()) added().push_back(&extra);
}

}  // namespace oanet::shaders
