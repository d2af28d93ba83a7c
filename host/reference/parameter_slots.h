// Where a layer's tensors live in the model's flat arenas (host/core/parameters.h is the one table
// of offsets; these structs only cache the offsets of one layer's tensors by name).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

#include "host/core/parameters.h"

namespace oanet::reference {

// The three arenas of one model, all in the layout of build_model_tables.
template <class T>
struct Arenas {
  const T* parameters = nullptr;  // parameters.total_size()
  T* gradients = nullptr;         // parameters.total_size(); accumulated into by every backward
  T* buffers = nullptr;           // buffers.total_size(): BatchNorm running statistics
};

// A 1×1 convolution "<name>.weight" (C_out×C_in×1×1) and "<name>.bias" (C_out).
struct ConvSlots {
  std::size_t weight = 0, bias = 0;
  std::int64_t c_in = 0, c_out = 0;
  static ConvSlots find(const ModelTables& tables, const std::string& name);
};

// An affine BatchNorm "<name>.{weight,bias}" (C) with "<name>.{running_mean,running_var}" (C).
struct BatchNormSlots {
  std::size_t weight = 0, bias = 0, running_mean = 0, running_var = 0;
  std::int64_t channels = 0;
  static BatchNormSlots find(const ModelTables& tables, const std::string& name);
};

}  // namespace oanet::reference
