// The Vulkan network behind the ModelBackend interface (host/core/model_api.h), so the trainer,
// the evaluator, check-parity and --compare-cpu drive it exactly like the CPU reference.
// One VulkanNetwork, its buffers sized for the largest B and N seen so far: training crops every
// batch to its own N, and a shape within that capacity allocates nothing (its graphs are recorded
// once, then replayed). A larger shape rebuilds the network once at the new maximum.
#pragma once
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
  // rt::DeviceUnavailable when there is no Vulkan device. Both constructors throw
  // PrecisionUnsupported (layers/precision.h) when the device cannot run |options|.precision.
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

  // The network, at this batch shape (for benchmarks and activations). A shape beyond its
  // capacity rebuilds it, which invalidates references to the previous one.
  VulkanNetwork& network(std::uint32_t batch, std::uint32_t points);
  rt::Context& context() { return *context_; }
  const KernelTuning& tuning() const { return tuning_; }
  // Device bytes held: the model arenas plus the network.
  std::uint64_t device_bytes() const;
  // Command graphs recorded over the backend's life (a shape seen again records none).
  std::size_t graphs_recorded() const;

 private:
  // Rebuilds the network for the largest of its capacity and (batch, points). To the new maximum,
  // not geometrically: memory is what is scarce (a few GiB at B 32, N 2000 of the default model),
  // and a new maximum N is rare once training has run a while.
  // Throws ShapeTooLarge (layers/network_footprint.h) before touching anything when the device
  // cannot hold the new capacity.
  void grow(std::uint32_t batch, std::uint32_t points);
  // The device-local heap minus what the context holds besides the current network.
  std::uint64_t available_device_bytes() const;

  std::unique_ptr<rt::Context> owned_context_;
  rt::Context* context_;
  NetworkOptions options_;
  KernelTuning tuning_;
  std::unique_ptr<ModelArenas> arenas_;
  std::uint64_t arena_bytes_ = 0;
  std::unique_ptr<VulkanNetwork> network_;
  std::size_t graphs_recorded_before_ = 0;  // by the networks grow() replaced
  std::int64_t num_batches_tracked_ = 0;
  std::int64_t adam_step_ = 0;
};

}  // namespace oanet::layers
