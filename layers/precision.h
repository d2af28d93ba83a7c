// The Vulkan network's precision modes. A mode picks kernels when a graph is recorded (never by a
// branch inside a kernel); docs/architecture.md lists the kernels that differ and why.
//   fast:  plain float32 with FMA accumulation: the 1×1 convolutions as plain matmuls with the
//          norm chain applied as the operand is loaded, the norm statistics in one dispatch
//          (compensated sums, float results), the pooling products summed by fma in chunks of k
//          with the chunks compensated. The default.
//          The pooling softmaxes and the products' pair operand and single division stay as in
//          exact mode: rounding the assignment S to float before its product over the points
//          tripled the default parity fixture's later-stage errors (docs/numerics.md).
//   exact: the forward rounds where the CPU reference's float path rounds (compensated convolution
//          and pooling sums, statistics and exponentials as float pairs): for parity checks.
// The backward kernels, the pooling softmaxes, the eight-point kernels and the losses are the same
// in both modes.
#pragma once
#include <optional>
#include <string>
#include <string_view>

namespace oanet::layers {

enum class Precision { kFast, kExact };

std::string precision_name(Precision precision);  // "fast", "exact"
// "fast" or "exact"; nullopt for anything else (the CLI adds its aliases and errors).
std::optional<Precision> parse_precision(std::string_view name);

}  // namespace oanet::layers
