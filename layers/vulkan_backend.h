// The Vulkan network behind the ModelBackend interface (host/core/model_api.h), so the trainer,
// the evaluator, check-parity and --compare-cpu drive it exactly like the CPU reference.
// One VulkanNetwork (buffers + recorded graphs) per batch shape, the few most recent kept: a shape
// seen again replays its graphs without allocating or recording.
#pragma once
#include <list>
#include <memory>

#include "host/core/model_api.h"
#include "layers/model_arenas.h"
#include "layers/recorder.h"
#include "layers/vulkan_network.h"
#include "runtime/context.h"

namespace oanet::layers {

class VulkanBackend final : public ModelBackend {
 public:
  // On the context chosen by the environment (OANET_DEVICE, OANET_VALIDATION); throws
  // rt::DeviceUnavailable when there is no Vulkan device.
  explicit VulkanBackend(const ModelConfig& config, NetworkOptions options = {});
  // On a context the caller owns (tests share one validated context).
  VulkanBackend(const ModelConfig& config, rt::Context& context, NetworkOptions options = {});
  ~VulkanBackend() override;

  std::string name() const override { return context_->device().name; }
  const ModelConfig& config() const override { return arenas_->config(); }

  void set_state(const ModelState<float>& state) override;
  ModelState<float> state() const override;
  void set_adam_state(const AdamState& adam) override;
  AdamState adam_state() const override;

  ForwardResult forward(const Batch& batch, bool training) override;
  StepReport train_step(const Batch& batch, std::int64_t step, const LossConfig& loss,
                        const AdamConfig& adam) override;
  std::vector<float> gradients() const override { return arenas_->download_gradients(); }

  // The network of this batch shape (created on first use), for benchmarks and activations.
  VulkanNetwork& network(std::uint32_t batch, std::uint32_t points);
  rt::Context& context() { return *context_; }
  const KernelTuning& tuning() const { return tuning_; }
  // Device bytes held: the model arenas plus every cached network.
  std::uint64_t device_bytes() const;

 private:
  // Training crops every batch to its own N, so shapes change often; two cover a training shape
  // and the validation shape interleaved, and bound the memory (a network at B 32, N 2000 of the
  // default model holds a few GiB).
  static constexpr std::size_t kCachedShapes = 2;

  std::unique_ptr<rt::Context> owned_context_;
  rt::Context* context_;
  NetworkOptions options_;
  KernelTuning tuning_;
  std::unique_ptr<ModelArenas> arenas_;
  std::uint64_t arena_bytes_ = 0;
  std::list<std::unique_ptr<VulkanNetwork>> networks_;  // most recently used first
  std::int64_t num_batches_tracked_ = 0;
  std::int64_t adam_step_ = 0;
};

}  // namespace oanet::layers
