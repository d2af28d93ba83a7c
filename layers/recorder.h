// What every layer records its kernels with: the graph, the workgroup sizes chosen for this device,
// the precision mode (which kernels to record), and a small placeholder buffer bound to the bindings a kernel variant does not read (a pipeline
// layout needs every declared binding filled).
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "host/parallel/communicator.h"
#include "layers/precision.h"
#include "net_kernels.h"
#include "runtime/device_info.h"
#include "runtime/graph.h"
#include "runtime/matmul.h"
#include "runtime/matmul_tuning.h"

namespace oanet::layers {

// The variants the recorders choose among for the network's kernels (shaders::net::*, declared
// in shaders/variants.txt): the texel twin, or the float16-map copy, where |on|.
inline rt::Features texels_if(bool on) { return rt::Features{}.with(rt::Feature::texel, on); }
inline rt::Features float16_if(bool on) { return rt::Features{}.with(rt::Feature::float16, on); }

// Workgroup sizes per device (specialization constants), all powers of two within its limits.
struct KernelTuning {
  std::uint32_t reduce_wg = 64;       // one workgroup per row / channel / sample
  std::uint32_t elementwise_wg = 256; // one invocation per element
  std::uint32_t transpose_tile = 16;  // TILE×TILE workgroups
  // Transposes of maps with both axes multiples of 4 as 4×4 blocks in registers
  // (transpose_blocks_forward): on CPU devices, where the shared-memory tile's loads and barrier
  // are the slow part; GPUs keep the tile (coalesced stores).
  bool transpose_blocks = false;
  std::uint32_t gram_wg = 64;         // the 45-entry Gram reduction (shared memory bound)
  // The row kernels' texel twins (the maps their loops read as texel buffers, where they fit): on
  // CPU devices, where a texel fetch is a vector gather and a storage-buffer load in a loop a loop
  // over the lanes; GPUs keep storage buffers (unmeasured there).
  bool texels = false;
  // The matmul configurations measured on this device for the network's products
  // (runtime/matmul_tuner.h); null: the device class's default (rt::matmul_config_for).
  std::shared_ptr<const rt::MatmulTuning> matmul;
};

// Sizes within |device|'s workgroup-invocation and shared-memory limits.
KernelTuning tuning_for(const rt::DeviceInfo& device);

// Where each layer's nodes begin in a graph's timed nodes (dispatches, copies, fills: what
// Graph::timings() lists), so that --profile can sum the GPU time per layer.
struct LayerMarks {
  std::vector<std::pair<std::string, std::size_t>> starts;  // layer name, first timed node
  std::size_t host_steps = 0;                              // untimed nodes recorded so far
  // GPU milliseconds per marked layer, in recording order, from Graph::timings() of one run.
  std::vector<std::pair<std::string, double>> sum(const std::vector<rt::NodeTiming>& t) const;
};

// Data-parallel training (docs/parallel.md): the ranks whose BatchNorm statistics and gradients a
// training graph makes global (layers/rank_sync_ops.h), and the HostShared buffer its host steps
// exchange them through. No ranks, or one: nothing is exchanged.
struct RankSync {
  parallel::Communicator* ranks = nullptr;
  const rt::Buffer* staging = nullptr;
};

class Recorder {
 public:
  Recorder(rt::Graph& graph, const KernelTuning& tuning, const rt::Buffer& placeholder,
           Precision precision, LayerMarks* marks = nullptr, RankSync rank_sync = {})
      : graph_(graph),
        tuning_(tuning),
        placeholder_(placeholder),
        precision_(precision),
        marks_(marks),
        rank_sync_(rank_sync) {}

  rt::Graph& graph() const { return graph_; }
  const KernelTuning& tuning() const { return tuning_; }
  Precision precision() const { return precision_; }
  // The fast kernels (fast and half mode).
  bool fast() const { return precision_ != Precision::kExact; }
  const RankSync& rank_sync() const { return rank_sync_; }
  // Whether training-mode statistics and gradients are exchanged with other ranks.
  bool synced() const { return rank_sync_.ranks && rank_sync_.ranks->size() > 1; }
  // Bound where a kernel variant ignores a binding (read-only, never written).
  rt::Binding unused() const { return rt::reads(placeholder_); }
  // Whether a kernel's texel twin may read |maps| (KernelTuning::texels or a float16 map among
  // them, which only texel views read, and each map fits the device's texel buffers); else its
  // storage-buffer module runs (which refuses a float16 map when the graph records it).
  bool texels_for(std::initializer_list<rt::BufferRange> maps) const;

  // rt::record_matmul with the configuration tuned for |op|'s class, where there is a tuning.
  void matmul(const rt::MatmulOp& op, rt::BufferRange a, rt::BufferRange b,
              rt::BufferRange c) const;

  // Groups covering |n| invocations of |wg| each, folded onto x and y so that no dimension
  // exceeds 65535 (the kernels rebuild the index as x + y · groups_x · WG).
  static rt::Groups fold_groups(std::uint64_t n, std::uint32_t wg);

  // The nodes recorded from now on belong to layer |name| (until the next mark).
  void mark(std::string name) const;
  // Graph::host_step, counted so that the layer marks stay aligned with the timed nodes.
  void host_step(std::function<void()> step, std::vector<rt::Binding> access,
                 std::string label) const;

 private:
  rt::Graph& graph_;
  const KernelTuning& tuning_;
  const rt::Buffer& placeholder_;
  Precision precision_;
  LayerMarks* marks_;
  RankSync rank_sync_;
};

}  // namespace oanet::layers
