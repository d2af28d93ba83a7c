// The project's checkpoint: one HDF5 file that moves weights both ways between this project and
// PyTorch (tools/import_pytorch_checkpoint.py, tools/export_pytorch_checkpoint.py).
//
// Layout (every tensor under its published state-dict name and PyTorch shape):
//   /                       attributes format = "oanet-vk checkpoint", format_version = 1,
//                           global_step (training steps done = the 0-based index of the next
//                           step; the published "epoch" key holds the same number)
//   /config                 attributes net_channels, clusters, net_depth, iter_num, side_channels,
//                           use_fundamental (0/1; absent in files written before it existed,
//                           which are essential-mode models: read as 0)
//   /state_dict/<name>      float32: parameters and BatchNorm running_mean/running_var;
//                           int64 scalar: <bn>.num_batches_tracked for every BatchNorm
//   /optimizer              attribute step (Adam updates applied)
//   /optimizer/exp_avg/<name>, /optimizer/exp_avg_sq/<name>
//                           float32, per parameter (absent while the Adam state is empty)
//   /metadata/numbers, /metadata/text
//                           free-form double / string attributes (e.g. best_acc)
// The parity fixtures share the /config attributes and the state-dict layout (group /params), so
// they are read by the same functions.
#pragma once
#include <cstdint>
#include <map>
#include <string>

#include "host/core/config.h"
#include "host/core/hdf5_file.h"
#include "host/core/model_api.h"
#include "host/core/parameters.h"

namespace oanet {

inline constexpr std::int64_t kCheckpointFormatVersion = 1;

struct CheckpointMetadata {
  std::map<std::string, double> numbers;    // e.g. "best_acc"
  std::map<std::string, std::string> text;  // e.g. "source"
};

struct Checkpoint {
  ModelConfig config;
  ModelState<float> state;  // layout of build_model_tables(config)
  AdamState adam;           // empty m/v: no update applied yet
  std::int64_t global_step = 0;
  CheckpointMetadata metadata;
};

// Writes |path| through an AtomicFile (base/atomic_file.h): a crash leaves either the old
// file or the new one, never a torn one (a stale <path>.tmp is ignored).
void save_checkpoint(const std::string& path, const Checkpoint& checkpoint);
// Rejects a missing, extra or mis-shaped tensor, naming the tensor and both shapes.
Checkpoint load_checkpoint(const std::string& path);

// The ModelConfig fields from the attributes of |group| ("/config" in checkpoints and fixtures).
ModelConfig read_model_config(const Hdf5File& file, const std::string& group);
void write_model_config(Hdf5File& file, const std::string& group, const ModelConfig& config);

// Every tensor of |tables| from |group|/<name>, plus one <bn>.num_batches_tracked per BatchNorm
// (all equal, since BatchNorms are always updated together). Anything missing, extra or
// mis-shaped is an oanet::Error listing each such tensor with both shapes.
ModelState<float> read_state_dict(const Hdf5File& file, const std::string& group,
                                  const ModelTables& tables);
void write_state_dict(Hdf5File& file, const std::string& group, const ModelTables& tables,
                      const ModelState<float>& state);

// A parity fixture's model: /config and /params.
struct FixtureModel {
  ModelConfig config;
  ModelState<float> state;
};
FixtureModel load_fixture_params(const std::string& path);

}  // namespace oanet
