// A command graph: dispatches, copies, fills and host steps recorded once and replayed many times.
//
// Every node declares the buffer ranges it reads and writes; the graph inserts a pipeline barrier
// only where a node conflicts with an earlier one (read-after-write, write-after-read,
// write-after-write on overlapping bytes), so independent dispatches run back to back.
//
//   rt::Graph g(ctx);
//   g.dispatch({rt::shader_module(kernel), {64, 1, 1}},          // kernel + local size
//              {rt::writes(y)},                                   // bindings, in binding order
//              Push{iterations, seed}, {groups});                 // push constants, group counts
//   g.host_step([&] { solve(host_buffer.mapped()); },            // ends segment 1
//               {rt::reads(host_buffer), rt::writes(host_out)});  // HostShared buffers only
//   g.dispatch(...);                                              // segment 2
//   for (...) { ctx.upload(x, fresh_input); g.run(); }            // replay with new data
//
// Segments: host_step() splits the graph. run() submits segment 1, waits for it, runs the host step
// (device writes are visible to it through the mapped HostShared buffers), then submits segment 2,
// and so on; it returns when the last segment finished, with every device write visible to
// Context::download. The memory of every Buffer named in a graph must outlive the graph: each
// binding is resolved to (VkBuffer, byte range) when the node is added, so the Buffer objects
// themselves may be moved (e.g. into a std::vector) but not destroyed. Push-constant values are
// copied when the node is added; to change a value per replay, put it in a buffer.
//
// Recording happens on the first run(); nodes cannot be added after it.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "runtime/buffer.h"
#include "runtime/context.h"
#include "runtime/descriptor_arena.h"
#include "runtime/hazard_tracker.h"
#include "runtime/kernel.h"

namespace oanet::rt {

enum class Access { Read, Write, ReadWrite };

// One binding (binding = its position in the list) or host-step access. A kernel declares each of
// its bindings a storage buffer (of float32 or float16 elements) or a uniform texel buffer of quads
// (read-only; see Graph::dispatch); the caller passes buffer ranges either way. A texel binding's
// view is RGBA32F or RGBA16F as the range's element says; a storage binding must declare the
// range's element.
struct Binding {
  BufferRange range;
  Access access = Access::Read;
};

// Whether |r| can be bound as a uniform texel buffer of quads on |d| (what Graph::dispatch checks
// for a texel binding): the device reads texel buffers of the range's format (RGBA32F, or RGBA16F
// for float16), the range's start is aligned to minTexelBufferOffsetAlignment, and its quads fit
// maxTexelBufferElements.
bool texel_bindable(const BufferRange& r, const DeviceInfo& d);

inline Binding reads(const Buffer& b) { return {whole(b), Access::Read}; }
inline Binding writes(const Buffer& b) { return {whole(b), Access::Write}; }
inline Binding read_writes(const Buffer& b) { return {whole(b), Access::ReadWrite}; }
inline Binding reads(BufferRange r) { return {r, Access::Read}; }
inline Binding writes(BufferRange r) { return {r, Access::Write}; }
inline Binding read_writes(BufferRange r) { return {r, Access::ReadWrite}; }

struct GraphOptions {
  // Per-node GPU timestamps (ignored where the device has none; see Graph::profiling()).
  bool profile = false;
  // Tests only: false records no hazard barriers, so synchronization validation must complain.
  bool emit_barriers = true;
};

struct NodeTiming {
  std::string label;
  double milliseconds = 0.0;
};

// Each node's median over several runs of one graph (Graph::timings() after each): a profile
// that one descheduled dispatch on a loaded machine does not move. Throws unless every run lists
// the same nodes.
std::vector<NodeTiming> median_timings(const std::vector<std::vector<NodeTiming>>& runs);

class Graph {
 public:
  explicit Graph(Context& context, GraphOptions options = {});
  ~Graph();
  Graph(const Graph&) = delete;
  Graph& operator=(const Graph&) = delete;

  // Records a dispatch of |kernel| with |bindings| (binding i = bindings[i]; their count must match
  // the shader's) and |push| (a trivially copyable struct laid out like the shader's push-constant
  // block, at most 128 bytes). Checks binding alignment and size, push size and group counts
  // against the device limits now, and creates (or reuses) the pipeline now. A texel binding gets
  // a buffer view, created now and kept with the graph, over its range rounded up to whole quads.
  template <class Push>
  void dispatch(const KernelSpec& kernel, std::vector<Binding> bindings, const Push& push,
                Groups groups, std::string label = {}) {
    static_assert(std::is_trivially_copyable_v<Push>, "push constants must be a plain struct");
    dispatch_bytes(kernel, std::move(bindings), &push, sizeof(Push), groups, std::move(label));
  }
  void dispatch_bytes(const KernelSpec& kernel, std::vector<Binding> bindings, const void* push,
                      std::size_t push_bytes, Groups groups, std::string label = {});
  // dst = src (equal sizes).
  void copy(BufferRange src, BufferRange dst, std::string label = {});
  // Every 32-bit word of |dst| = |word| (0 gives float 0.0f). Offset and size multiples of 4.
  void fill(BufferRange dst, std::uint32_t word, std::string label = {});
  // Ends the current segment; run() calls |step| after it completed and before the next segment.
  // |host_access| lists what the step reads and writes; each must be a HostShared buffer.
  void host_step(std::function<void()> step, std::vector<Binding> host_access,
                 std::string label = {});

  // Submits every segment in order, running the host steps in between; blocks until done.
  void run();

  Context& context() const { return context_; }
  std::size_t node_count() const { return nodes_.size(); }
  std::size_t segment_count() const;
  // Barriers inserted for hazards inside segments (fixed once recorded).
  std::size_t hazard_barrier_count() const { return hazard_barriers_; }
  bool profiling() const { return query_pool_ != VK_NULL_HANDLE; }
  // GPU time of each dispatch/copy/fill of the last run(), in node order (empty unless profiling).
  std::vector<NodeTiming> timings() const;

 private:
  enum class Kind { Dispatch, Copy, Fill, HostStep };
  // A binding resolved when its node is added: the block's VkBuffer and absolute byte range.
  struct Resolved {
    VkBuffer buffer = VK_NULL_HANDLE;
    std::uint64_t offset = 0, size = 0;
    Access access = Access::Read;
    Element element = Element::kFloat32;
    VkBufferView texels = VK_NULL_HANDLE;  // a texel binding's view (owned by the graph)
  };
  struct Node {
    Kind kind = Kind::Dispatch;
    std::string label;
    const Pipeline* pipeline = nullptr;
    std::vector<Resolved> bindings;
    std::vector<std::uint8_t> push;
    Groups groups;
    std::uint32_t fill_word = 0;
    std::function<void()> step;
  };
  struct Segment {
    VkCommandBuffer cmd = VK_NULL_HANDLE;
    std::function<void()> host_step;  // after this segment; empty for the last
    std::uint32_t first_query = 0;  // its first timestamp query (profiling)
  };

  void check_storage_binding(const Resolved& b, const char* what, std::uint32_t binding,
                             bool declared_float16) const;
  void create_texel_view(Resolved& b, const char* what, std::uint32_t binding);
  static std::vector<Resolved> resolve(const std::vector<Binding>& bindings, const char* what);
  void record();
  void record_node(VkCommandBuffer cmd, const Node& node, std::uint32_t* query);
  void record_barrier_if_needed(VkCommandBuffer cmd, const Node& node);
  void bind_descriptors(VkCommandBuffer cmd, const Node& node);
  static std::vector<RangeAccess> accesses_of(const Node& node);

  Context& context_;
  GraphOptions options_;
  std::vector<Node> nodes_;
  std::vector<Segment> segments_;
  bool recorded_ = false;
  std::size_t hazard_barriers_ = 0;
  HazardTracker hazards_;
  std::unique_ptr<DescriptorArena> descriptors_;
  std::vector<VkBufferView> texel_views_;
  VkQueryPool query_pool_ = VK_NULL_HANDLE;
  std::vector<std::string> timed_labels_;
};

}  // namespace oanet::rt
