#include "layers/model_arenas.h"

#include "base/error.h"

namespace oanet::layers {

namespace {

constexpr std::uint64_t kAlignFloats = 64;

std::vector<std::uint64_t> padded_offsets(const TensorTable& table, std::uint64_t* total) {
  std::vector<std::uint64_t> offsets;
  std::uint64_t next = 0;
  for (const TensorSpec& spec : table.specs()) {
    offsets.push_back(next);
    next += (spec.size + kAlignFloats - 1) / kAlignFloats * kAlignFloats;
  }
  *total = std::max<std::uint64_t>(next, kAlignFloats);
  return offsets;
}

std::size_t spec_index(const TensorTable& table, const std::string& name) {
  const TensorSpec& spec = table.at(name);
  return static_cast<std::size_t>(&spec - table.specs().data());
}

}  // namespace

ModelArenas::ModelArenas(rt::Context& context, const ModelConfig& config)
    : context_(context), config_(config), tables_(build_model_tables(config)) {
  parameter_offsets_ = padded_offsets(tables_.parameters, &parameter_floats_);
  running_offsets_ = padded_offsets(tables_.buffers, &running_floats_);
  const std::vector<float> zero_params(parameter_floats_, 0.0f);
  for (rt::Buffer* b : {&parameters_, &gradients_, &adam_m_, &adam_v_}) {
    *b = context_.allocate_array<float>(parameter_floats_);
    context_.upload(*b, zero_params);
  }
  running_ = context_.allocate_array<float>(running_floats_);
  context_.upload(running_, std::vector<float>(running_floats_, 0.0f));
}

rt::BufferRange ModelArenas::parameter_range(const rt::Buffer& arena,
                                             const std::string& name) const {
  const std::size_t i = spec_index(tables_.parameters, name);
  return rt::float_range(arena, parameter_offsets_[i], tables_.parameters.specs()[i].size);
}

rt::BufferRange ModelArenas::running_range(const std::string& name) const {
  const std::size_t i = spec_index(tables_.buffers, name);
  return rt::float_range(running_, running_offsets_[i], tables_.buffers.specs()[i].size);
}

ConvViews ModelArenas::conv(const std::string& name) const {
  const TensorSpec& w = tables_.parameters.at(name + ".weight");
  return ConvViews{parameter_range(parameters_, name + ".weight"),
                   parameter_range(parameters_, name + ".bias"),
                   parameter_range(gradients_, name + ".weight"),
                   parameter_range(gradients_, name + ".bias"),
                   static_cast<std::uint32_t>(w.shape[1]), static_cast<std::uint32_t>(w.shape[0])};
}

BatchNormViews ModelArenas::batch_norm(const std::string& name) const {
  return BatchNormViews{parameter_range(parameters_, name + ".weight"),
                        parameter_range(parameters_, name + ".bias"),
                        parameter_range(gradients_, name + ".weight"),
                        parameter_range(gradients_, name + ".bias"),
                        running_range(name + ".running_mean"),
                        running_range(name + ".running_var")};
}

std::vector<float> ModelArenas::to_device_layout(const std::vector<float>& values,
                                                 const TensorTable& table,
                                                 const std::vector<std::uint64_t>& offsets,
                                                 std::uint64_t padded) const {
  OANET_CHECK(values.size() == table.total_size(), "model arena: ", values.size(),
              " values given for a table of ", table.total_size());
  std::vector<float> out(padded, 0.0f);
  for (std::size_t i = 0; i < table.specs().size(); ++i) {
    const TensorSpec& s = table.specs()[i];
    std::copy_n(values.begin() + static_cast<std::ptrdiff_t>(s.offset), s.size,
                out.begin() + static_cast<std::ptrdiff_t>(offsets[i]));
  }
  return out;
}

std::vector<float> ModelArenas::to_table_layout(const rt::Buffer& arena, const TensorTable& table,
                                                const std::vector<std::uint64_t>& offsets) const {
  const std::vector<float> device = context_.download<float>(arena);
  std::vector<float> out(table.total_size());
  for (std::size_t i = 0; i < table.specs().size(); ++i) {
    const TensorSpec& s = table.specs()[i];
    std::copy_n(device.begin() + static_cast<std::ptrdiff_t>(offsets[i]), s.size,
                out.begin() + static_cast<std::ptrdiff_t>(s.offset));
  }
  return out;
}

void ModelArenas::upload_parameters(const std::vector<float>& values) {
  context_.upload(parameters_, to_device_layout(values, tables_.parameters, parameter_offsets_,
                                                parameter_floats_));
}
std::vector<float> ModelArenas::download_parameters() const {
  return to_table_layout(parameters_, tables_.parameters, parameter_offsets_);
}
void ModelArenas::upload_running(const std::vector<float>& values) {
  context_.upload(running_,
                  to_device_layout(values, tables_.buffers, running_offsets_, running_floats_));
}
std::vector<float> ModelArenas::download_running() const {
  return to_table_layout(running_, tables_.buffers, running_offsets_);
}
std::vector<float> ModelArenas::download_gradients() const {
  return to_table_layout(gradients_, tables_.parameters, parameter_offsets_);
}
void ModelArenas::upload_adam(const std::vector<float>& m, const std::vector<float>& v) {
  context_.upload(adam_m_,
                  to_device_layout(m, tables_.parameters, parameter_offsets_, parameter_floats_));
  context_.upload(adam_v_,
                  to_device_layout(v, tables_.parameters, parameter_offsets_, parameter_floats_));
}
std::vector<float> ModelArenas::download_adam_m() const {
  return to_table_layout(adam_m_, tables_.parameters, parameter_offsets_);
}
std::vector<float> ModelArenas::download_adam_v() const {
  return to_table_layout(adam_v_, tables_.parameters, parameter_offsets_);
}
void ModelArenas::zero_adam() {
  const std::vector<float> zero(parameter_floats_, 0.0f);
  context_.upload(adam_m_, zero);
  context_.upload(adam_v_, zero);
}

}  // namespace oanet::layers
