// The model's tensors on the device: parameters, their gradients, Adam's moments and the BatchNorm
// running statistics, each one buffer laid out by host/core/parameters.h's tables — with every
// tensor's start rounded up to 64 floats (256 bytes, the largest minStorageBufferOffsetAlignment
// Vulkan allows), so that any tensor can be bound as its own range. Padding stays zero, so the
// one Adam dispatch over the whole arena leaves it zero.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "host/core/model_api.h"
#include "host/core/parameters.h"
#include "layers/norm_ops.h"
#include "runtime/context.h"

namespace oanet::layers {

// A 1×1 convolution's tensors.
struct ConvViews {
  rt::BufferRange weight, bias;      // C_out×C_in, C_out
  rt::BufferRange d_weight, d_bias;  // gradients, overwritten by backward
  std::uint32_t c_in = 0, c_out = 0;
};

class ModelArenas {
 public:
  ModelArenas(rt::Context& context, const ModelConfig& config);

  const ModelConfig& config() const { return config_; }
  const ModelTables& tables() const { return tables_; }

  ConvViews conv(const std::string& name) const;          // "<name>.weight", "<name>.bias"
  BatchNormViews batch_norm(const std::string& name) const;  // "<name>.{weight,bias,running_*}"

  // Whole arenas (padded layout).
  const rt::Buffer& parameters() const { return parameters_; }
  const rt::Buffer& gradients() const { return gradients_; }
  const rt::Buffer& adam_m() const { return adam_m_; }
  const rt::Buffer& adam_v() const { return adam_v_; }
  const rt::Buffer& running() const { return running_; }
  std::uint64_t parameter_floats() const { return parameter_floats_; }

  // Host (table layout) <-> device (padded layout).
  void upload_parameters(const std::vector<float>& values);
  std::vector<float> download_parameters() const;
  void upload_running(const std::vector<float>& values);
  std::vector<float> download_running() const;
  std::vector<float> download_gradients() const;
  void upload_adam(const std::vector<float>& m, const std::vector<float>& v);
  std::vector<float> download_adam_m() const;
  std::vector<float> download_adam_v() const;
  void zero_adam();

 private:
  rt::BufferRange parameter_range(const rt::Buffer& arena, const std::string& name) const;
  rt::BufferRange running_range(const std::string& name) const;
  std::vector<float> to_device_layout(const std::vector<float>& values, const TensorTable& table,
                                      const std::vector<std::uint64_t>& offsets,
                                      std::uint64_t padded) const;
  std::vector<float> to_table_layout(const rt::Buffer& arena, const TensorTable& table,
                                     const std::vector<std::uint64_t>& offsets) const;

  rt::Context& context_;
  ModelConfig config_;
  ModelTables tables_;
  std::vector<std::uint64_t> parameter_offsets_, running_offsets_;  // padded, per spec
  std::uint64_t parameter_floats_ = 0, running_floats_ = 0;
  rt::Buffer parameters_, gradients_, adam_m_, adam_v_, running_;
};

}  // namespace oanet::layers
