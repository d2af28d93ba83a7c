// The Vulkan network's precision modes. A mode picks kernels when a graph is recorded (never by a
// branch inside a kernel); docs/architecture.md lists the kernels that differ and why.
//   fast:  plain float32 with FMA accumulation: the 1×1 convolutions as plain matmuls with the
//          norm chain applied as the operand is loaded, the norm statistics in one dispatch
//          (compensated sums, float results), the pooling products summed by fma in chunks of k
//          with the chunks compensated. The default.
//          The pooling softmaxes and the products' single division stay as in exact mode, and
//          DiffUnpool's pair operand: rounding the assignment S to float before its product over
//          the points tripled the default parity fixture's later-stage errors, and e's float
//          alone in DiffUnpool's product took its eval/e_hat past the rule; DiffPool's product
//          takes e's float (within the rule, half the terms; docs/numerics.md).
//   half:  the fast mode (but with DiffPool's pair operand: with e's float alone, its default
//          parity fixture's errors grew up to 3.4×) with the stored maps (every convolution's and pooling product's output,
//          the transposes and the concatenation: what docs/architecture.md calls the network's
//          maps) in float16, rounded once as they are stored and read back as float through
//          RGBA16F texel views; weights, statistics, logits, softmaxes, gradients and every sum
//          stay float32. Half the bytes of the maps, for GPUs where moving them costs more than the
//          arithmetic; optional, on devices with 16-bit storage and RGBA16F texel buffers.
//   exact: the forward rounds where the CPU reference's float path rounds (compensated convolution
//          and pooling sums, statistics and exponentials as float pairs): for parity checks.
// The backward kernels, the pooling softmaxes, the eight-point kernels and the losses are the same
// in every mode.
// On the CPU, fast (the default) runs the fast CPU network (host/cpu: OpenBLAS products, fused
// norm chains, float), float the CPU reference in float, and double the reference in double where
// a command computes in double (the parity check). This file holds the one table of every
// precision name, both backends' (no aliases: "fast" names each backend's fast path, "float" the
// CPU reference alone; on Vulkan it is an error that says to use exact).
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/option_error.h"
#include "runtime/buffer.h"
#include "runtime/device_info.h"

namespace oanet::layers {

enum class Precision { kFast, kExact, kHalf };       // the Vulkan network's modes
enum class CpuPrecision { kFast, kFloat, kDouble };  // the fast CPU network; the reference's scalar

// Which backend's names precision_choices lists.
enum class PrecisionsOf { kBoth, kVulkan, kCpu };
// Every name a precision option accepts (the CLI's --precision, MatcherOptions::precision), in
// the table's order: fast (both), exact, half (Vulkan), float, double (the CPU reference).
std::vector<std::string> precision_choices(PrecisionsOf of = PrecisionsOf::kBoth);

std::string precision_name(Precision precision);
std::string precision_name(CpuPrecision precision);
// The Vulkan mode named |name|; nullopt for any other name.
std::optional<Precision> parse_precision(std::string_view name);
// The Vulkan mode |name| selects, |default_mode| when it is empty. Any other name is a
// PrecisionUnsupported saying what to use ("float": exact, the mode rounded as the CPU
// reference's float path).
Precision vulkan_precision(std::string_view name, Precision default_mode = Precision::kFast);
// The CPU precision |name| selects, |default_mode| when it is empty; a Vulkan-only mode or an
// unknown name is a PrecisionUnsupported.
CpuPrecision cpu_precision(std::string_view name, CpuPrecision default_mode = CpuPrecision::kFast);
// The element of the network's stored maps in |precision|: float16 in half mode, else float32.
rt::Element map_element(Precision precision);
// Why |device| cannot run |precision|, naming both ("" when it can): half mode needs float16
// storage buffers and RGBA16F uniform texel buffers.
std::string precision_unsupported(Precision precision, const rt::DeviceInfo& device);

// A precision the device cannot run, or no precision at all: an OptionError on the field
// "precision" (the CLI's exit 2: a combination the user asked for).
class PrecisionUnsupported : public OptionError {
 public:
  explicit PrecisionUnsupported(const std::string& reason) : OptionError("precision", reason) {}
};
// Throws PrecisionUnsupported with precision_unsupported's reason.
void check_precision_runs(Precision precision, const rt::DeviceInfo& device);

}  // namespace oanet::layers
