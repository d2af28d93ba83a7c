// What every layer records its kernels with: the graph, the workgroup sizes chosen for this device,
// and a small placeholder buffer bound to the bindings a kernel variant does not read (a pipeline
// layout needs every declared binding filled).
#pragma once
#include <cstdint>

#include "runtime/device_info.h"
#include "runtime/graph.h"

namespace oanet::layers {

// Workgroup sizes per device (specialization constants), all powers of two within its limits.
struct KernelTuning {
  std::uint32_t reduce_wg = 64;       // one workgroup per row / channel / sample
  std::uint32_t elementwise_wg = 256; // one invocation per element
  std::uint32_t transpose_tile = 16;  // TILE×TILE workgroups
  std::uint32_t gram_wg = 64;         // the 45-entry Gram reduction (shared memory bound)
  bool gram_double = false;           // accumulate XwX in float64 (device has shaderFloat64)
};

// Sizes within |device|'s workgroup-invocation and shared-memory limits.
KernelTuning tuning_for(const rt::DeviceInfo& device, bool shader_float64);

class Recorder {
 public:
  Recorder(rt::Graph& graph, const KernelTuning& tuning, const rt::Buffer& placeholder)
      : graph_(graph), tuning_(tuning), placeholder_(placeholder) {}

  rt::Graph& graph() const { return graph_; }
  const KernelTuning& tuning() const { return tuning_; }
  // Bound where a kernel variant ignores a binding (read-only, never written).
  rt::Binding unused() const { return rt::reads(placeholder_); }

  // Groups covering |n| invocations of |wg| each, folded onto x and y so that no dimension
  // exceeds 65535 (the kernels rebuild the index as x + y · groups_x · WG).
  static rt::Groups fold_groups(std::uint64_t n, std::uint32_t wg);

 private:
  rt::Graph& graph_;
  const KernelTuning& tuning_;
  const rt::Buffer& placeholder_;
};

}  // namespace oanet::layers
