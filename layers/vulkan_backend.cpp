#include "layers/vulkan_backend.h"

#include <algorithm>

#include "base/error.h"
#include "layers/matmul_shapes.h"
#include "layers/network_footprint.h"
#include "runtime/matmul_tuner.h"

namespace oanet::layers {

namespace {

// Points per sample of the products the matmul is tuned on: the published N.
constexpr std::uint32_t kTuningPoints = 2000;

// The device's workgroup sizes and its matmul configurations: measured on the network's products
// at first use of the device, then read from the cache (runtime/matmul_tuning_cache.h).
KernelTuning tuned_kernels(rt::Context& context, const ModelConfig& config) {
  KernelTuning tuning = tuning_for(context.device());
  rt::MatmulTuningOptions options;
  options.shapes = network_matmul_shapes(config, kTuningPoints);
  tuning.matmul =
      std::make_shared<const rt::MatmulTuning>(rt::tuned_matmul_config(context, options));
  return tuning;
}

}  // namespace

VulkanBackend::VulkanBackend(const ModelConfig& config, NetworkOptions options)
    : owned_context_(std::make_unique<rt::Context>()),
      context_(owned_context_.get()),
      options_(options) {
  check_precision_runs(options.precision, context_->device());
  tuning_ = tuned_kernels(*context_, config);
  const std::uint64_t before = context_->memory_stats().allocated_bytes;
  arenas_ = std::make_unique<ModelArenas>(*context_, config);
  arena_bytes_ = context_->memory_stats().allocated_bytes - before;
}

VulkanBackend::VulkanBackend(const ModelConfig& config, rt::Context& context,
                             NetworkOptions options)
    : context_(&context), options_(options) {
  check_precision_runs(options.precision, context_->device());
  tuning_ = tuned_kernels(*context_, config);
  const std::uint64_t before = context_->memory_stats().allocated_bytes;
  arenas_ = std::make_unique<ModelArenas>(*context_, config);
  arena_bytes_ = context_->memory_stats().allocated_bytes - before;
}

VulkanBackend::~VulkanBackend() {
  network_.reset();
  arenas_.reset();
}

void VulkanBackend::set_state(const ModelState<float>& state) {
  arenas_->upload_parameters(state.parameters);
  arenas_->upload_running(state.buffers);
  num_batches_tracked_ = state.num_batches_tracked;
}

ModelState<float> VulkanBackend::state() const {
  ModelState<float> s;
  s.parameters = arenas_->download_parameters();
  s.buffers = arenas_->download_running();
  s.num_batches_tracked = num_batches_tracked_;
  return s;
}

void VulkanBackend::set_adam_state(const AdamState& adam) {
  if (adam.m.empty() && adam.v.empty()) {
    arenas_->zero_adam();
  } else {
    arenas_->upload_adam(adam.m, adam.v);
  }
  adam_step_ = adam.step;
}

AdamState VulkanBackend::adam_state() const {
  AdamState a;
  a.m = arenas_->download_adam_m();
  a.v = arenas_->download_adam_v();
  a.step = adam_step_;
  return a;
}

VulkanNetwork& VulkanBackend::network(std::uint32_t batch, std::uint32_t points) {
  if (!network_ || batch > network_->batch_capacity() || points > network_->points_capacity()) {
    grow(batch, points);
  }
  network_->use_shape(batch, points);
  return *network_;
}

std::uint64_t VulkanBackend::available_device_bytes() const {
  std::uint64_t heap = 0;
  for (const rt::MemoryHeapInfo& h : context_->device().heaps)
    if (h.device_local) heap = std::max(heap, h.size_bytes);
  // What the context holds besides the network about to be replaced (the arenas, a caller's own
  // buffers) stays allocated.
  const std::uint64_t held = context_->memory_stats().allocated_bytes -
                             (network_ ? network_->device_bytes() : 0);
  return heap > held ? heap - held : 0;
}

void VulkanBackend::grow(std::uint32_t batch, std::uint32_t points) {
  if (network_) {
    batch = std::max(batch, network_->batch_capacity());
    points = std::max(points, network_->points_capacity());
  }
  // Before anything is freed or allocated: a shape the device cannot hold fails whole, here.
  check_network_fits(arenas_->config(), batch, points, options_.precision, context_->device(),
                     available_device_bytes());
  if (network_) graphs_recorded_before_ += network_->graphs_recorded();
  // The old buffers and the graphs recorded over them go before the larger ones are allocated.
  network_.reset();
  network_ = std::make_unique<VulkanNetwork>(*context_, *arenas_, tuning_, batch, points, options_);
}

std::size_t VulkanBackend::graphs_recorded() const {
  return graphs_recorded_before_ + (network_ ? network_->graphs_recorded() : 0);
}

ForwardResult VulkanBackend::forward(const Batch& batch, bool training) {
  OANET_CHECK(batch.batch > 0 && batch.points > 0, "forward: empty batch (", batch.batch, "×",
              batch.points, ")");
  ForwardResult r =
      network(static_cast<std::uint32_t>(batch.batch), static_cast<std::uint32_t>(batch.points))
          .forward(batch, training);
  if (training) ++num_batches_tracked_;
  return r;
}

StepReport VulkanBackend::train_step(const Batch& batch, std::int64_t step, const LossConfig& loss,
                                     const AdamConfig& adam) {
  OANET_CHECK(batch.batch > 0 && batch.points > 0, "train_step: empty batch (", batch.batch, "×",
              batch.points, ")");
  StepReport r =
      network(static_cast<std::uint32_t>(batch.batch), static_cast<std::uint32_t>(batch.points))
          .train_step(batch, step, loss, adam, adam_step_);
  ++num_batches_tracked_;
  if (!r.skipped) ++adam_step_;
  return r;
}

std::uint64_t VulkanBackend::device_bytes() const {
  return arena_bytes_ + (network_ ? network_->device_bytes() : 0);
}

}  // namespace oanet::layers
