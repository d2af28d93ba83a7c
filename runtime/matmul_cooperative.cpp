#include "runtime/matmul_cooperative.h"

#include <algorithm>

#include "runtime/errors.h"
#include "runtime_kernels.h"

namespace oanet::rt {
namespace {

// The features of |op|'s variant (shaders/variants.txt: every one has a bias).
Features cooperative_features(const MatmulOp& op, Cooperative kind) {
  return Features{Feature::bias, kind == Cooperative::kNvidia ? Feature::nvidia : Feature::emulated}
      .with(Feature::affine_relu, op.prologue.affine_relu != nullptr)
      .with(Feature::addend, op.epilogue.addend != nullptr);
}

}  // namespace

std::uint64_t CooperativeGeometry::shared_bytes(Cooperative kind) const {
  // The shader's tiles: A and B (float16 fragments, floats in the emulation) with rows padded by
  // 8 elements, and the float accumulators with rows padded by 4.
  const std::uint64_t element = kind == Cooperative::kNvidia ? 2 : 4;
  const std::uint64_t bk = std::uint64_t{ksteps} * lk;
  return element * (bm() * (bk + 8) + bk * (bn() + 8)) + 4ull * bm() * (bn() + 4);
}

CooperativeGeometry cooperative_geometry(Cooperative kind, const DeviceInfo& d) {
  if (kind == Cooperative::kEmulated) return {16, 8, 8, 2, 1, 1, 2, 2, 8};
  const DeviceInfo::FragmentShape& f = d.cooperative_matrix;
  return {f.m, f.n, f.k, 2, 2, 2, 2, std::max(32 / std::max(f.k, 1u), 1u), d.subgroup_size};
}

void check_cooperative(Cooperative kind, const DeviceInfo& d) {
  OANET_CHECK(kind != Cooperative::kNvidia || d.supports_cooperative_matrix(), d.name,
              " has no VK_NV_cooperative_matrix fragments of float16 with float32 accumulation "
              "(with shaderFloat16 and vulkanMemoryModel); the nvidia cooperative matmul cannot "
              "run there: choose the tiles (cooperative none), or re-tune with oanet tune");
  // The emulated modules are built into the test binaries only (shaders/variants.txt).
  OANET_CHECK(shaders::find_module(shaders::runtime::matmul_cooperative,
                                   cooperative_features(MatmulOp{}, kind)) != nullptr,
              "this binary has no ", cooperative_name(kind),
              " cooperative matmul modules (the emulated ones are built into the test binaries "
              "only): choose the tiles (cooperative none), or re-tune with oanet tune");
  const CooperativeGeometry g = cooperative_geometry(kind, d);
  OANET_CHECK(g.lanes > 0 && g.lm * g.ln % g.lanes == 0 &&
                  g.invocations() <= d.max_workgroup_invocations &&
                  g.invocations() <= d.max_workgroup_size[0],
              "the ", cooperative_name(kind), " cooperative matmul's workgroup of ",
              g.invocations(), " invocations does not fit ", d.name);
  OANET_CHECK(g.shared_bytes(kind) <= d.max_shared_memory_bytes, "the ", cooperative_name(kind),
              " cooperative matmul needs ", g.shared_bytes(kind), " bytes of shared memory; ",
              d.name, " has ", d.max_shared_memory_bytes);
}

bool cooperative_serves(const MatmulOp& op, Element b, Element c) {
  return op.epilogue.bias && !op.compensated && !op.pair.divisor && b == Element::kFloat16 &&
         c == Element::kFloat16;
}

void record_cooperative_matmul(Graph& graph, const MatmulOp& op, const MatmulPush& push,
                               Cooperative kind, OperandQuads quads,
                               std::vector<Binding> bindings) {
  const CooperativeGeometry g = cooperative_geometry(kind, graph.context().device());
  const KernelSpec kernel(
      shader_module(shaders::runtime::matmul_cooperative, cooperative_features(op, kind)),
      {g.invocations(), 1, 1},
      {g.lm, g.ln, g.lk, g.fm, g.fn, g.warps_m, g.warps_n, g.ksteps, op.transpose_a, op.transpose_b,
       g.lanes, quads.a, quads.b});
  graph.dispatch(kernel, std::move(bindings), push,
                 Groups{groups_for(op.n, g.bn()), groups_for(op.m, g.bm()), op.batch});
}

}  // namespace oanet::rt
