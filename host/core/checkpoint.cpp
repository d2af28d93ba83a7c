// Checkpoint and fixture-parameter I/O over the tensor table. Layout: checkpoint.h.
#include "host/core/checkpoint.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <vector>

#include "base/atomic_file.h"
#include "base/error.h"
#include "host/core/hdf5_probe.h"

namespace oanet {
namespace {

constexpr const char* kFormatName = "oanet-vk checkpoint";
constexpr const char* kStateDictGroup = "/state_dict";
constexpr const char* kOptimizerGroup = "/optimizer";
constexpr const char* kConfigGroup = "/config";
constexpr std::size_t kProblemsListed = 20;  // longer lists say "and N more"

struct ExpectedTensor {
  std::string name;
  std::vector<std::int64_t> shape;  // PyTorch shape; empty for a scalar
};

std::vector<std::string> batchnorm_step_names(const ModelTables& tables) {
  std::vector<std::string> names;
  const std::string suffix = ".running_mean";
  for (const TensorSpec& spec : tables.buffers.specs()) {
    if (spec.role != TensorRole::kRunningMean) continue;
    names.push_back(spec.name.substr(0, spec.name.size() - suffix.size()) +
                    ".num_batches_tracked");
  }
  return names;
}

std::vector<ExpectedTensor> expected_tensors(const TensorTable& table) {
  std::vector<ExpectedTensor> out;
  for (const TensorSpec& spec : table.specs()) out.push_back({spec.name, spec.shape});
  return out;
}

// What the file's /config says, for error messages.
std::string describe_file_config(const Hdf5File& file) {
  try {
    const ModelConfig c = read_model_config(file, kConfigGroup);
    return detail::concat("the file's /config: net_channels ", c.net_channels, ", clusters ",
                          c.clusters, ", net_depth ", c.net_depth, ", iter_num ", c.iter_num,
                          ", side_channels ", c.side_channels, ", use_fundamental ",
                          c.use_fundamental ? 1 : 0);
  } catch (const Error&) {
    return "the file has no readable /config";
  }
}

// Every member of |group| must be one of |expected| with the same shape and vice versa.
void check_group_matches(const Hdf5File& file, const std::string& group,
                         const std::vector<ExpectedTensor>& expected,
                         const std::string& file_config) {
  OANET_CHECK(file.exists(group), file.path(), ": group '", group,
              "' is missing; the file is not a checkpoint or fixture of this project");
  const std::vector<std::string> found = file.list(group);
  const std::set<std::string> found_names(found.begin(), found.end());
  std::set<std::string> expected_names;
  std::vector<std::string> problems;
  for (const ExpectedTensor& tensor : expected) {
    expected_names.insert(tensor.name);
    if (!found_names.count(tensor.name)) {
      problems.push_back(detail::concat("missing tensor '", tensor.name, "' (expected shape ",
                                        shape_to_string(tensor.shape), ", found none)"));
      continue;
    }
    const std::vector<std::int64_t> shape = file.shape(group + "/" + tensor.name);
    if (shape != tensor.shape) {
      problems.push_back(detail::concat("tensor '", tensor.name, "' has shape ",
                                        shape_to_string(shape), ", expected ",
                                        shape_to_string(tensor.shape)));
    }
  }
  for (const std::string& name : found) {
    if (expected_names.count(name)) continue;
    const std::string object = group + "/" + name;
    std::string shape = "a group";
    try {
      shape = "shape " + shape_to_string(file.shape(object));
    } catch (const Error&) {
      // Not a dataset: reported as a group.
    }
    problems.push_back(detail::concat("extra tensor '", name, "' (", shape,
                                      ", expected none: not part of this model)"));
  }
  if (problems.empty()) return;
  std::string list;
  for (std::size_t i = 0; i < std::min(problems.size(), kProblemsListed); ++i)
    list += "\n  " + problems[i];
  if (problems.size() > kProblemsListed)
    list += detail::concat("\n  and ", problems.size() - kProblemsListed, " more");
  throw Error(detail::concat(file.path(), ": '", group, "' does not match the model built for it (",
                             file_config, "): ", problems.size(), " problem(s):", list,
                             "\nCheck that the model configuration matches the file."));
}

// Every value of |object| finite and, for a variance, not negative: a NaN weight or a negative
// running variance loads silently otherwise and every prediction is garbage.
void check_values(const Hdf5File& file, const std::string& object,
                  const std::vector<float>& values, bool non_negative) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    OANET_CHECK(std::isfinite(values[i]), file.path(), ": tensor '", object, "' element ", i,
                " is ", values[i], ", not finite (the checkpoint is corrupt or its training "
                "diverged)");
    OANET_CHECK(!non_negative || values[i] >= 0, file.path(), ": tensor '", object, "' element ",
                i, " is ", values[i], ", negative (it is a variance: the checkpoint is corrupt)");
  }
}

// Whether a tensor of |table| holds a variance (a BatchNorm running_var, Adam's exp_avg_sq).
using NonNegative = std::function<bool(const TensorSpec&)>;

void read_table(const Hdf5File& file, const std::string& group, const TensorTable& table,
                std::vector<float>& arena, const NonNegative& non_negative) {
  arena.assign(table.total_size(), 0.0f);
  for (const TensorSpec& spec : table.specs()) {
    const std::string object = group + "/" + spec.name;
    const HostArray<float> tensor = file.read<float>(object, spec.shape);
    check_values(file, object, tensor.data, non_negative(spec));
    std::copy(tensor.data.begin(), tensor.data.end(), arena.begin() + spec.offset);
  }
}

bool is_running_variance(const TensorSpec& spec) { return spec.role == TensorRole::kRunningVar; }

// A count the file stores (a step, a number of updates): never negative.
std::int64_t read_count(const Hdf5File& file, const std::string& object, const char* name) {
  const std::int64_t value = file.read_attribute_int(object, name);
  OANET_CHECK(value >= 0, file.path(), ": attribute '", name, "' of '", object, "' is ", value,
              ", a count must not be negative");
  return value;
}

void write_table(Hdf5File& file, const std::string& group, const TensorTable& table,
                 const std::vector<float>& arena, const char* what) {
  OANET_CHECK(arena.size() == table.total_size(), file.path(), ": ", what, " has ", arena.size(),
              " values but the model has ", table.total_size(), "; it belongs to another model");
  for (const TensorSpec& spec : table.specs())
    file.write<float>(group + "/" + spec.name, arena.data() + spec.offset, spec.shape);
}

void write_optimizer(Hdf5File& file, const ModelTables& tables, const AdamState& adam) {
  file.create_group(kOptimizerGroup);
  file.write_attribute(kOptimizerGroup, "step", adam.step);
  if (adam.m.empty() && adam.v.empty()) return;
  write_table(file, std::string(kOptimizerGroup) + "/exp_avg", tables.parameters, adam.m,
              "the Adam first moment");
  write_table(file, std::string(kOptimizerGroup) + "/exp_avg_sq", tables.parameters, adam.v,
              "the Adam second moment");
}

AdamState read_optimizer(const Hdf5File& file, const ModelTables& tables) {
  AdamState adam;
  OANET_CHECK(file.has_attribute(kOptimizerGroup, "step"), file.path(),
              ": attribute 'step' of '/optimizer' is missing; the checkpoint is incomplete");
  adam.step = read_count(file, kOptimizerGroup, "step");
  const std::string m_group = std::string(kOptimizerGroup) + "/exp_avg";
  const std::string v_group = std::string(kOptimizerGroup) + "/exp_avg_sq";
  if (!file.exists(m_group) && !file.exists(v_group)) return adam;  // no update applied yet
  const std::vector<ExpectedTensor> expected = expected_tensors(tables.parameters);
  check_group_matches(file, m_group, expected, describe_file_config(file));
  check_group_matches(file, v_group, expected, describe_file_config(file));
  read_table(file, m_group, tables.parameters, adam.m, [](const TensorSpec&) { return false; });
  read_table(file, v_group, tables.parameters, adam.v, [](const TensorSpec&) { return true; });
  return adam;
}

void write_metadata(Hdf5File& file, const CheckpointMetadata& metadata) {
  file.create_group("/metadata/numbers");
  file.create_group("/metadata/text");
  for (const auto& [name, value] : metadata.numbers)
    file.write_attribute("/metadata/numbers", name, value);
  for (const auto& [name, value] : metadata.text)
    file.write_attribute("/metadata/text", name, value);
}

CheckpointMetadata read_metadata(const Hdf5File& file) {
  CheckpointMetadata metadata;
  if (file.exists("/metadata/numbers")) {
    for (const std::string& name : file.attribute_names("/metadata/numbers"))
      metadata.numbers[name] = file.read_attribute_double("/metadata/numbers", name);
  }
  if (file.exists("/metadata/text")) {
    for (const std::string& name : file.attribute_names("/metadata/text"))
      metadata.text[name] = file.read_attribute_string("/metadata/text", name);
  }
  return metadata;
}

// torch.save writes a zip archive (PyTorch >= 1.6) or a pickle (protocol 2: byte 0x80) — the
// published model_best.pth is one of those; an HDF5 file starts with its own signature.
bool looks_like_pytorch_checkpoint(const std::string& path) {
  std::error_code error;  // a FIFO would block the read: Hdf5File refuses what is not a file
  if (!std::filesystem::is_regular_file(path, error)) return false;
  std::ifstream in(path, std::ios::binary);
  std::array<char, 4> head{};
  if (!in.read(head.data(), head.size())) return false;
  const bool zip = head[0] == 'P' && head[1] == 'K' && head[2] == 3 && head[3] == 4;
  const bool pickle = static_cast<unsigned char>(head[0]) == 0x80;
  return zip || pickle;
}

void write_checkpoint_file(const std::string& path, const Checkpoint& checkpoint) {
  const ModelTables tables = build_model_tables(checkpoint.config);
  Hdf5File file(path, Hdf5File::Mode::kTruncate);
  file.write_attribute("/", "format", std::string(kFormatName));
  file.write_attribute("/", "format_version", kCheckpointFormatVersion);
  file.write_attribute("/", "global_step", checkpoint.global_step);
  write_model_config(file, kConfigGroup, checkpoint.config);
  write_state_dict(file, kStateDictGroup, tables, checkpoint.state);
  write_optimizer(file, tables, checkpoint.adam);
  write_metadata(file, checkpoint.metadata);
  file.flush();
  file.close();
}

// Checkpoints and fixtures written before the attribute existed are essential-mode models.
bool read_use_fundamental(const Hdf5File& file, const std::string& group) {
  if (!file.has_attribute(group, "use_fundamental")) return false;
  const std::int64_t value = file.read_attribute_int(group, "use_fundamental");
  OANET_CHECK(value == 0 || value == 1, file.path(), ": attribute 'use_fundamental' of '", group,
              "' is ", value, ", expected 0 (essential) or 1 (fundamental)");
  return value == 1;
}

}  // namespace

ModelConfig read_model_config(const Hdf5File& file, const std::string& group) {
  ModelConfig config;
  const auto read = [&](const char* name) {
    OANET_CHECK(file.has_attribute(group, name), file.path(), ": attribute '", name, "' of '",
                group, "' is missing; the model configuration cannot be read");
    const std::int64_t value = file.read_attribute_int(group, name);
    OANET_CHECK(value >= 0 && value <= std::numeric_limits<int>::max(), file.path(),
                ": attribute '", name, "' of '", group, "' is ", value,
                ", out of range for a model size");
    return static_cast<int>(value);
  };
  config.net_channels = read("net_channels");
  config.clusters = read("clusters");
  config.net_depth = read("net_depth");
  config.iter_num = read("iter_num");
  config.side_channels = read("side_channels");
  config.use_fundamental = read_use_fundamental(file, group);
  try {
    config.validate();
  } catch (const Error& e) {
    throw Error(file.path() + ": '" + group + "': " + e.what());
  }
  return config;
}

void write_model_config(Hdf5File& file, const std::string& group, const ModelConfig& config) {
  config.validate();
  file.create_group(group);
  file.write_attribute(group, "net_channels", std::int64_t{config.net_channels});
  file.write_attribute(group, "clusters", std::int64_t{config.clusters});
  file.write_attribute(group, "net_depth", std::int64_t{config.net_depth});
  file.write_attribute(group, "iter_num", std::int64_t{config.iter_num});
  file.write_attribute(group, "side_channels", std::int64_t{config.side_channels});
  file.write_attribute(group, "use_fundamental", std::int64_t{config.use_fundamental ? 1 : 0});
}

ModelState<float> read_state_dict(const Hdf5File& file, const std::string& group,
                                  const ModelTables& tables) {
  std::vector<ExpectedTensor> expected = expected_tensors(tables.parameters);
  for (const ExpectedTensor& t : expected_tensors(tables.buffers)) expected.push_back(t);
  const std::vector<std::string> step_names = batchnorm_step_names(tables);
  for (const std::string& name : step_names) expected.push_back({name, {}});
  check_group_matches(file, group, expected, describe_file_config(file));

  ModelState<float> state;
  read_table(file, group, tables.parameters, state.parameters,
             [](const TensorSpec&) { return false; });
  read_table(file, group, tables.buffers, state.buffers, is_running_variance);
  for (std::size_t i = 0; i < step_names.size(); ++i) {
    // Read as a double: HDF5's conversion to int64 would truncate 2.5 to 2.
    const double stored = file.read<double>(group + "/" + step_names[i]).data.at(0);
    OANET_CHECK(stored == std::trunc(stored) && std::abs(stored) < 0x1p53, file.path(), ": '",
                group, "/", step_names[i], "' is ", stored, ", not a count");
    const auto value = static_cast<std::int64_t>(stored);
    OANET_CHECK(value >= 0, file.path(), ": '", group, "/", step_names[i], "' is ", value,
                ", a count must not be negative");
    if (i == 0) state.num_batches_tracked = value;
    OANET_CHECK(value == state.num_batches_tracked, file.path(), ": '", group, "/",
                step_names[i], "' is ", value, " but '", group, "/", step_names[0], "' is ",
                state.num_batches_tracked,
                "; this project keeps one count for all BatchNorms (they update together)");
  }
  return state;
}

void write_state_dict(Hdf5File& file, const std::string& group, const ModelTables& tables,
                      const ModelState<float>& state) {
  write_table(file, group, tables.parameters, state.parameters, "the parameter arena");
  write_table(file, group, tables.buffers, state.buffers, "the BatchNorm buffer arena");
  for (const std::string& name : batchnorm_step_names(tables))
    file.write<std::int64_t>(group + "/" + name, &state.num_batches_tracked, {});
}

namespace {

// The header of the closed temporary, read back before it replaces the last good checkpoint:
// a write HDF5 did not report as failed still has to produce a file that opens.
void verify_header(const std::string& temporary, const std::string& target,
                   const Checkpoint& checkpoint) {
  try {
    const Hdf5File file(temporary, Hdf5File::Mode::kRead);
    OANET_CHECK(file.read_attribute_string("/", "format") == kFormatName &&
                    file.read_attribute_int("/", "format_version") == kCheckpointFormatVersion &&
                    file.read_attribute_int("/", "global_step") == checkpoint.global_step,
                "the header differs from what was written");
    read_model_config(file, kConfigGroup);
  } catch (const Error& e) {
    throw Error(detail::concat("cannot write '", target, "': the file written ('", temporary,
                               "') does not read back (", e.what(), "); '", target,
                               "' is unchanged"));
  }
}

}  // namespace

void save_checkpoint(const std::string& path, const Checkpoint& checkpoint) {
  AtomicFile file(path);
  write_checkpoint_file(file.temporary(), checkpoint);
  verify_header(file.temporary(), path, checkpoint);
  file.commit();
}

namespace {

Checkpoint read_checkpoint_file(const std::string& path) {
  OANET_CHECK(!looks_like_pytorch_checkpoint(path), path,
              " is a PyTorch checkpoint (torch.save), not an oanet-vk one: convert it first with "
              "python3 tools/import_pytorch_checkpoint.py ", path,
              " OUT.h5 (add --use_fundamental for a fundamental-mode model such as the GL3D one; "
              "see README, 'Published checkpoints') and pass OUT.h5");
  Hdf5File file(path, Hdf5File::Mode::kRead);
  OANET_CHECK(file.has_attribute("/", "format") &&
                  file.read_attribute_string("/", "format") == kFormatName,
              path, " is not an oanet-vk checkpoint (no 'format' attribute \"", kFormatName,
              "\"); convert a PyTorch model_best.pth with tools/import_pytorch_checkpoint.py");
  const std::int64_t version = file.read_attribute_int("/", "format_version");
  OANET_CHECK(version >= 1 && version <= kCheckpointFormatVersion, path,
              ": checkpoint format version ", version, " is not supported (this build reads up to ",
              kCheckpointFormatVersion, "); use a newer oanet");
  Checkpoint checkpoint;
  checkpoint.config = read_model_config(file, kConfigGroup);
  const ModelTables tables = build_model_tables(checkpoint.config);
  checkpoint.global_step = read_count(file, "/", "global_step");
  checkpoint.state = read_state_dict(file, kStateDictGroup, tables);
  checkpoint.adam = read_optimizer(file, tables);
  checkpoint.metadata = read_metadata(file);
  return checkpoint;
}

FixtureModel read_fixture_params(const std::string& path) {
  Hdf5File file(path, Hdf5File::Mode::kRead);
  FixtureModel model;
  model.config = read_model_config(file, kConfigGroup);
  model.state = read_state_dict(file, "/params", build_model_tables(model.config));
  return model;
}

}  // namespace

Checkpoint load_checkpoint(const std::string& path) {
  return read_hdf5_file(path, [&] { return read_checkpoint_file(path); });
}

FixtureModel load_fixture_params(const std::string& path) {
  return read_hdf5_file(path, [&] { return read_fixture_params(path); });
}

}  // namespace oanet
