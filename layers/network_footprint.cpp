#include "layers/network_footprint.h"

#include <algorithm>

#include "layers/eight_point_ops.h"
#include "layers/workspace.h"

namespace oanet::layers {
namespace {

// Adds buffers as VulkanNetwork allocates them, keeping the total and the largest.
class Tally {
 public:
  explicit Tally(NetworkFootprint* f) : f_(f) {}
  void add(std::uint64_t count, const char* what, rt::Element element = rt::Element::kFloat32) {
    const std::uint64_t bytes = count * rt::element_bytes(element);
    f_->device_bytes += bytes;
    if (bytes > f_->largest_buffer_bytes) {
      f_->largest_buffer_bytes = bytes;
      f_->largest_buffer = what;
    }
  }
  // allocate_norm_stats of a norm chain over |channels| inputs.
  void norm_stats(std::uint64_t b, std::uint64_t channels, bool instance) {
    if (instance) add(4 * b * channels, "instance-norm statistics");
    add(4 * channels, "batch-norm statistics");
    add(2 * b * channels, "norm affine terms");
  }

 private:
  NetworkFootprint* f_;
};

// |maps|: the element of the stored maps (map_element of the precision).
void block(Tally& t, const ModelConfig& config, std::uint64_t b, std::uint64_t n,
           rt::Element maps) {
  const std::uint64_t c = config.net_channels, k = config.clusters;
  t.add(b * c * n, "a B·C·N feature map", maps);  // conv1 output
  for (int i = 0; i < config.blocks_per_part(); ++i) {
    for (int pointcn = 0; pointcn < 2; ++pointcn) {  // l1_1, l1_2: two chains, hidden, output
      t.norm_stats(b, c, true);
      t.norm_stats(b, c, true);
      t.add(b * c * n, "a B·C·N feature map", maps);
      t.add(b * c * n, "a B·C·N feature map", maps);
    }
    t.norm_stats(b, c, true);  // OAFilter units 1..3, then h, t, v and the output
    t.norm_stats(b, k, false);
    t.norm_stats(b, c, true);
    for (int m = 0; m < 4; ++m) t.add(b * c * k, "a B·C·K cluster map", maps);
  }
  for (int pool = 0; pool < 2; ++pool) {  // down1, up1: embedding chain and assignment B·K·N
    t.norm_stats(b, c, true);
    t.add(b * k * n, "the pooling assignments (B·K·N floats)");
  }
  t.add(b * c * k, "a B·C·K cluster map", maps);  // down1 output
  t.add(b * 2 * c * n, "the concatenation (B·2C·N elements)", maps);
  t.add(b * n, "the logits");
}

}  // namespace

NetworkFootprint network_footprint(const ModelConfig& config, std::uint32_t batch,
                                   std::uint32_t points, Precision precision) {
  NetworkFootprint f;
  Tally t(&f);
  // VulkanNetwork's per-point buffers hold the capacity's rows padded to quads.
  const std::uint32_t slots = quad_pitch(points);
  const std::uint64_t b = batch, n = slots, c = config.net_channels, k = config.clusters;
  t.add(4, "placeholder");
  // Workspace: the buffers of its constructor, in its sizes.
  const WorkspaceSizes w = workspace_sizes(config, batch, slots, precision);
  t.add(w.activated, "the norm-chain scratch (B·2C·N floats)");
  t.add(w.activation, "the norm-chain gradient scratch (B·2C·N floats)");
  t.add(w.weight_grad, "the weight-gradient scratch");
  t.add(w.normalizer, "the softmax normalizers");
  t.add(w.point_grad, "a B·C·N feature map");
  for (int i = 0; i < 2; ++i) t.add(w.embed, "the pooling scratch (B·K·N floats)");
  for (int i = 0; i < 4; ++i) t.add(w.cluster, "a B·C·K cluster map");
  // BlockGradients.
  for (int i = 0; i < 2; ++i) t.add(b * 2 * c * n, "the gradient scratch (B·2C·N floats)");
  t.add(b * c * n, "a B·C·N feature map");
  for (int i = 0; i < 2; ++i) t.add(b * c * k, "a B·C·K cluster map");
  // Inputs and, per stage, the block, its input and the eight-point buffers.
  t.add(b * n * 4, "the correspondences");
  t.add(b * n, "the labels");
  t.add(std::max<std::uint64_t>(b * n * config.side_channels, 1), "the side channels");
  for (int s = 0; s < config.stages(); ++s) {
    block(t, config, b, n, map_element(precision));
    t.add(b * config.stage_input_channels(s) * n, "a stage input");
    for (int i = 0; i < 4; ++i) t.add(b * n, "per-point weights");  // weights, residual, d_logits, host logits
    t.add(b * kGramValues, "Gram matrices");
    t.add(b * 9 + b * 18 + b * 8, "eight-point results");
  }
  t.add(1 + 8, "flags");
  return f;
}

void check_network_fits(const ModelConfig& config, std::uint32_t batch, std::uint32_t points,
                        Precision precision, const rt::DeviceInfo& device,
                        std::uint64_t available_bytes) {
  const NetworkFootprint f = network_footprint(config, batch, points, precision);
  const auto fits = [&](std::uint32_t n) {
    const NetworkFootprint g = network_footprint(config, batch, n, precision);
    return g.largest_buffer_bytes <= device.max_storage_buffer_range &&
           g.largest_buffer_bytes <= device.max_memory_allocation_bytes &&
           g.device_bytes <= available_bytes;
  };
  if (fits(points)) return;
  std::uint32_t lo = 0, hi = points;  // the largest N that fits: fits(lo), !fits(hi)
  while (hi - lo > 1) {
    const std::uint32_t mid = lo + (hi - lo) / 2;
    (fits(mid) ? lo : hi) = mid;
  }
  const std::string shape = detail::concat("N = ", points, " correspondences at batch size ", batch,
                                           " (C ", config.net_channels, ", K ", config.clusters,
                                           ", depth ", config.net_depth, ")");
  const std::string advice =
      lo > 0 ? detail::concat("; at this batch size N up to ", lo,
                              " fits: subsample the correspondences or use a smaller batch")
             : std::string("; use a smaller batch or a smaller model");
  if (f.largest_buffer_bytes > device.max_storage_buffer_range)
    throw ShapeTooLarge(detail::concat(
        shape, " needs a buffer of ", f.largest_buffer_bytes, " bytes for ", f.largest_buffer,
        ", more than one binding may hold on ", device.name, " (maxStorageBufferRange ",
        device.max_storage_buffer_range, " bytes)", advice));
  if (f.largest_buffer_bytes > device.max_memory_allocation_bytes)
    throw ShapeTooLarge(detail::concat(
        shape, " needs a buffer of ", f.largest_buffer_bytes, " bytes for ", f.largest_buffer,
        ", more than one allocation may hold on ", device.name, " (maxMemoryAllocationSize ",
        device.max_memory_allocation_bytes, " bytes)", advice));
  throw ShapeTooLarge(detail::concat(shape, " needs ", f.device_bytes >> 20,
                                     " MiB of device memory, but ", device.name, " has ",
                                     available_bytes >> 20, " MiB available", advice));
}

}  // namespace oanet::layers
