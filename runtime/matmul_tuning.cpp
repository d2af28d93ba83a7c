#include "runtime/matmul_tuning.h"

#include <cstdio>
#include <cstring>

#include "runtime_kernels.h"

namespace oanet::rt {
namespace {

// FNV-1a, 64 bits: a changed byte of any matmul module changes the version.
std::uint64_t fnv1a(std::uint64_t hash, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) hash = (hash ^ p[i]) * 0x100000001b3ull;
  return hash;
}

// Over the variants of both matmul kernels built into every binary (not the testing ones).
std::string matmul_kernel_version() {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (const shaders::Kernel* kernel :
       {&shaders::runtime::matmul, &shaders::runtime::matmul_cooperative})
    for (const shaders::Variant& v : kernel->variants) {
      hash = fnv1a(hash, v.module->name, std::strlen(v.module->name));
      hash = fnv1a(hash, v.module->words, v.module->size_bytes);
    }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

}  // namespace

MatmulTuningKey matmul_tuning_key(const DeviceInfo& device) {
  static const std::string kernel_version = matmul_kernel_version();
  return {device.vendor_id, device.device_id, device.driver_version, device.driver_name,
          kernel_version};
}

const char* transpose_class_name(std::size_t cls) {
  static const char* const kNames[] = {"A*B", "At*B", "A*Bt", "At*Bt"};
  return cls < 4 ? kNames[cls] : "?";
}

const MatmulConfig& MatmulTuning::config_for(const MatmulOp& op) const {
  const auto& own = per_class[transpose_class(op)];
  return own ? *own : overall;
}

}  // namespace oanet::rt
