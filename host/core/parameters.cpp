#include "host/core/parameters.h"

#include "base/error.h"

namespace oanet {

void TensorTable::add(std::string name, std::vector<std::int64_t> shape, TensorRole role,
                      int stage) {
  std::size_t size = 1;
  for (std::int64_t d : shape) size *= static_cast<std::size_t>(d);
  OANET_CHECK(!index_.count(name), "tensor '", name, "' added twice to the table");
  index_.emplace(name, specs_.size());
  specs_.push_back(TensorSpec{std::move(name), std::move(shape), total_, size, role, stage});
  total_ += size;
}

const TensorSpec* TensorTable::find(const std::string& name) const {
  auto it = index_.find(name);
  return it == index_.end() ? nullptr : &specs_[it->second];
}

const TensorSpec& TensorTable::at(const std::string& name) const {
  const TensorSpec* spec = find(name);
  OANET_CHECK(spec != nullptr, "no tensor named '", name, "' in this model");
  return *spec;
}

namespace {

class TableBuilder {
 public:
  TableBuilder(ModelTables& tables, int stage, std::string prefix)
      : tables_(tables), stage_(stage), prefix_(std::move(prefix)) {}

  void conv(const std::string& name, std::int64_t c_in, std::int64_t c_out) {
    tables_.parameters.add(prefix_ + name + ".weight", {c_out, c_in, 1, 1},
                           TensorRole::kConvWeight, stage_);
    tables_.parameters.add(prefix_ + name + ".bias", {c_out}, TensorRole::kConvBias, stage_);
  }
  void batchnorm(const std::string& name, std::int64_t c) {
    tables_.parameters.add(prefix_ + name + ".weight", {c}, TensorRole::kBnWeight, stage_);
    tables_.parameters.add(prefix_ + name + ".bias", {c}, TensorRole::kBnBias, stage_);
    tables_.buffers.add(prefix_ + name + ".running_mean", {c}, TensorRole::kRunningMean, stage_);
    tables_.buffers.add(prefix_ + name + ".running_var", {c}, TensorRole::kRunningVar, stage_);
  }
  // PointCN(c_in -> c_out): conv.{1 BN, 3 conv, 5 BN, 7 conv} and shot_cut when c_in != c_out.
  void pointcn(const std::string& name, std::int64_t c_in, std::int64_t c_out) {
    batchnorm(name + ".conv.1", c_in);
    conv(name + ".conv.3", c_in, c_out);
    batchnorm(name + ".conv.5", c_out);
    conv(name + ".conv.7", c_out, c_out);
    if (c_in != c_out) conv(name + ".shot_cut", c_in, c_out);
  }
  // OAFilter(c, k): conv1.{1 BN(c), 3 conv}, conv2.{0 BN(k), 2 conv k×k}, conv3.{2 BN(c), 4 conv}.
  void oafilter(const std::string& name, std::int64_t c, std::int64_t k) {
    batchnorm(name + ".conv1.1", c);
    conv(name + ".conv1.3", c, c);
    batchnorm(name + ".conv2.0", k);
    conv(name + ".conv2.2", k, k);
    batchnorm(name + ".conv3.2", c);
    conv(name + ".conv3.4", c, c);
  }
  // diff_pool / diff_unpool embedding: conv.{1 BN(c), 3 conv c -> k}.
  void pool_embedding(const std::string& name, std::int64_t c, std::int64_t k) {
    batchnorm(name + ".conv.1", c);
    conv(name + ".conv.3", c, k);
  }

 private:
  ModelTables& tables_;
  int stage_;
  std::string prefix_;
};

}  // namespace

ModelTables build_model_tables(const ModelConfig& config) {
  config.validate();
  ModelTables tables;
  const std::int64_t c = config.net_channels;
  const std::int64_t k = config.clusters;
  const int half = config.blocks_per_part();
  for (int stage = 0; stage < config.stages(); ++stage) {
    TableBuilder b(tables, stage, config.stage_prefix(stage) + ".");
    b.conv("conv1", config.stage_input_channels(stage), c);
    for (int i = 0; i < half; ++i) b.pointcn("l1_1." + std::to_string(i), c, c);
    b.pool_embedding("down1", c, k);
    for (int i = 0; i < half; ++i) b.oafilter("l2." + std::to_string(i), c, k);
    b.pool_embedding("up1", c, k);
    for (int i = 0; i < half; ++i) b.pointcn("l1_2." + std::to_string(i), i == 0 ? 2 * c : c, c);
    b.conv("output", c, 1);
  }
  return tables;
}

}  // namespace oanet
