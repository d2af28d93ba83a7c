#include "host/reference/parameter_slots.h"

#include "base/error.h"

namespace oanet::reference {

ConvSlots ConvSlots::find(const ModelTables& tables, const std::string& name) {
  const TensorSpec& weight = tables.parameters.at(name + ".weight");
  const TensorSpec& bias = tables.parameters.at(name + ".bias");
  OANET_CHECK(weight.shape.size() == 4 && bias.shape.size() == 1 && bias.shape[0] == weight.shape[0],
              "convolution '", name, "' has weight shape ", weight.shape.size(),
              "-d; expected C_out×C_in×1×1 with a C_out bias");
  return ConvSlots{weight.offset, bias.offset, weight.shape[1], weight.shape[0]};
}

BatchNormSlots BatchNormSlots::find(const ModelTables& tables, const std::string& name) {
  const TensorSpec& weight = tables.parameters.at(name + ".weight");
  return BatchNormSlots{weight.offset, tables.parameters.at(name + ".bias").offset,
                        tables.buffers.at(name + ".running_mean").offset,
                        tables.buffers.at(name + ".running_var").offset, weight.shape[0]};
}

}  // namespace oanet::reference
