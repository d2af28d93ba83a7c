// The one table of model tensors. Every consumer — the CPU reference, the Vulkan buffers, the
// checkpoint and fixture I/O, Adam — iterates over it, so names, shapes and offsets live only here.
//
// Names are the published PyTorch state-dict names ("weights_init.l1_1.0.conv.3.weight"); shapes
// are the PyTorch shapes (conv weights C_out×C_in×1×1). Two tables exist per model:
//   parameters: trainable tensors (conv weight/bias, BatchNorm weight/bias), one flat arena;
//   buffers:    BatchNorm running_mean / running_var, a second flat arena.
// num_batches_tracked is one int64 shared by all BatchNorms (they are always updated together).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "host/core/config.h"

namespace oanet {

enum class TensorRole : std::uint8_t {
  kConvWeight,   // C_out×C_in×1×1
  kConvBias,     // C_out
  kBnWeight,     // γ, C
  kBnBias,       // β, C
  kRunningMean,  // buffer, C
  kRunningVar,   // buffer, C
};

struct TensorSpec {
  std::string name;                 // state-dict name
  std::vector<std::int64_t> shape;  // PyTorch shape
  std::size_t offset = 0;           // in elements, into its arena
  std::size_t size = 0;             // elements
  TensorRole role = TensorRole::kConvWeight;
  int stage = 0;                    // which OANBlock it belongs to
};

class TensorTable {
 public:
  void add(std::string name, std::vector<std::int64_t> shape, TensorRole role, int stage);
  const std::vector<TensorSpec>& specs() const { return specs_; }
  std::size_t total_size() const { return total_; }
  // nullptr when absent.
  const TensorSpec* find(const std::string& name) const;
  // Throws oanet::Error naming |name| when absent.
  const TensorSpec& at(const std::string& name) const;

 private:
  std::vector<TensorSpec> specs_;
  std::unordered_map<std::string, std::size_t> index_;
  std::size_t total_ = 0;
};

struct ModelTables {
  TensorTable parameters;
  TensorTable buffers;
};

// The tables of the OANet described by |config|, in module order (stage, then layer).
ModelTables build_model_tables(const ModelConfig& config);

// Flat storage for one model: parameters and BatchNorm buffers, laid out by ModelTables.
template <class T>
struct ModelState {
  std::vector<T> parameters;
  std::vector<T> buffers;
  std::int64_t num_batches_tracked = 0;
};

}  // namespace oanet
