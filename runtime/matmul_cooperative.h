// The cooperative-matrix matmul (shaders/runtime/matmul_cooperative.comp): the products of a bias
// whose B and C are float16 maps, on fragments of float16 values with float32 accumulation. record_matmul (runtime/matmul.h) sends a product here when its configuration
// names a Cooperative kind and cooperative_serves(); the tuner picks kNvidia by measurement
// (runtime/matmul_tuner.h). Beyond the tiled float16 variants' rounding, A and the affine-mapped B are
// rounded to float16 as they are staged.
#pragma once
#include <cstdint>

#include "runtime/device_info.h"
#include "runtime/graph.h"
#include "runtime/matmul.h"

namespace oanet::rt {

// The workgroup of the kernel: WARPS_M × WARPS_N fragment owners (subgroups) of |lanes|
// invocations, each holding FM × FN accumulator fragments of LM × LN, K staged KSTEPS · LK at a
// time (the shader's specialization constants).
struct CooperativeGeometry {
  std::uint32_t lm, ln, lk, fm, fn, warps_m, warps_n, ksteps, lanes;
  std::uint32_t bm() const { return warps_m * fm * lm; }  // rows of C per workgroup
  std::uint32_t bn() const { return warps_n * fn * ln; }  // columns of C per workgroup
  std::uint32_t invocations() const { return lanes * warps_m * warps_n; }
  std::uint64_t shared_bytes(Cooperative kind) const;
};

// |kind|'s geometry on |device|: kNvidia the device's fragment shape, 2x2 subgroups of 2x2
// fragments (64x64 outputs per workgroup with 16x16 fragments), K tiles of 32; kEmulated a small
// asymmetric one (16x8x8 fragments, 1x2 owners of 2x1, lanes of 8: 32x16 outputs) so that tests
// tell rows from columns.
CooperativeGeometry cooperative_geometry(Cooperative kind, const DeviceInfo& device);

// Throws unless |kind| (not kNone) can run on |device|: the extension for kNvidia, the workgroup
// and shared-memory limits for both.
void check_cooperative(Cooperative kind, const DeviceInfo& device);

// Whether the kernel computes |op| with these operand and output elements: plain accumulation
// with a bias (and optionally the affine-ReLU prologue and the addend), B and C float16.
bool cooperative_serves(const MatmulOp& op, Element b, Element c);

// Which stored operands may be read as aligned quads along their rows (record_matmul decides, as
// for the tiles).
struct OperandQuads {
  bool a = false, b = false;
};

// Records |op| (cooperative_serves) with |bindings| laid out as matmul.comp's bias variants', for a
// |kind| check_cooperative accepted (record_matmul checks its configuration first).
void record_cooperative_matmul(Graph& graph, const MatmulOp& op, const MatmulPush& push,
                               Cooperative kind, OperandQuads quads, std::vector<Binding> bindings);

}  // namespace oanet::rt
