// A compute kernel: one embedded SPIR-V module (a variant of shaders/<owner>/<stem>.comp, as
// shaders/variants.txt declares them) with specialization constants.
// Specialization-constant convention for every shader in shaders/:
//   constant_id 0, 1, 2 = local_size_x, y, z (layout(local_size_x_id = 0, ...) in the shader);
//   constant_id 3 + i   = constants[i] (tile sizes, transposes, op selectors: see the shader).
// Shapes go in push constants, never in specialization constants, so one pipeline serves every
// shape; the most a shape selects is an alignment class (e.g. QUADS: rows a multiple of 4), so a
// kernel has at most a few pipelines whatever the shapes.
#pragma once
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "shaders/kernel_table.h"

namespace oanet::rt {

using shaders::Feature;
using shaders::Features;
using shaders::ShaderModule;

// |kernel|'s module with |features| (shaders::module_name); throws where this binary has none.
const ShaderModule& shader_module(const shaders::Kernel& kernel, Features features = {});

struct KernelSpec {
  KernelSpec(const ShaderModule& shader_module, std::array<std::uint32_t, 3> local = {1, 1, 1},
             std::vector<std::uint32_t> specialization = {})
      : shader(&shader_module), local_size(local), constants(std::move(specialization)) {}

  const ShaderModule* shader;
  std::array<std::uint32_t, 3> local_size = {1, 1, 1};
  std::vector<std::uint32_t> constants;  // constant_id 3, 4, ...

  bool operator==(const KernelSpec&) const = default;
};

// Workgroup counts of a dispatch.
struct Groups {
  std::uint32_t x = 1, y = 1, z = 1;
};

// ceil(n / per_group): the group count that covers |n| items.
constexpr std::uint32_t groups_for(std::uint64_t n, std::uint32_t per_group) {
  return static_cast<std::uint32_t>((n + per_group - 1) / per_group);
}

}  // namespace oanet::rt
