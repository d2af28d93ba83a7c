#include "host/train/training_checkpoint.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "host/core/error.h"

namespace oanet {
namespace {

// A finite number of the metadata: NaN or Inf in a resumed state is a corrupt checkpoint.
double number(const Checkpoint& c, const std::string& key, const std::string& path) {
  const auto it = c.metadata.numbers.find(key);
  OANET_CHECK(it != c.metadata.numbers.end(), path, ": metadata '", key,
              "' is missing; only checkpoints written by `oanet train` can be resumed");
  OANET_CHECK(std::isfinite(it->second), path, ": metadata '", key, "' is ", it->second,
              ", not a finite number (the checkpoint is corrupt)");
  return it->second;
}

// Counts are stored as doubles, exact up to 2^53; casting a fraction, a NaN or a value beyond
// int64 would silently (or undefinedly) resume from another state.
constexpr double kLargestExactCount = 0x1p53;

std::int64_t integer(const Checkpoint& c, const std::string& key, const std::string& path,
                     double minimum = 0) {
  const double value = number(c, key, path);
  OANET_CHECK(value == std::trunc(value) && value >= minimum && value <= kLargestExactCount, path,
              ": metadata '", key, "' is ", value, ", expected an integer in ", minimum, "..2^53",
              " (the checkpoint is corrupt)");
  return static_cast<std::int64_t>(value);
}

// The seed as put_training_state writes it: decimal digits that fit 64 bits.
std::uint64_t parse_seed(const std::string& text, const std::string& path) {
  const bool digits = !text.empty() && text.size() <= 20 &&
                      text.find_first_not_of("0123456789") == std::string::npos;
  errno = 0;
  const unsigned long long value = digits ? std::strtoull(text.c_str(), nullptr, 10) : 0;
  OANET_CHECK(digits && errno == 0, path, ": metadata 'train_seed' is '", text,
              "', not a decimal 64-bit seed (the checkpoint is corrupt)");
  return value;
}

void check_same(const char* option, double ours, double theirs, const std::string& path) {
  OANET_CHECK(ours == theirs, "--resume: ", option, " is ", ours, " but the run in ", path,
              " used ", theirs, "; give the same value to continue that run");
}

}  // namespace

void put_training_state(const TrainingState& state, Checkpoint& checkpoint) {
  auto& numbers = checkpoint.metadata.numbers;
  // 64-bit seeds do not fit a double exactly: stored as text.
  checkpoint.metadata.text["train_seed"] = std::to_string(state.sampler.seed);
  numbers["sampler_epoch"] = static_cast<double>(state.sampler.epoch);
  numbers["sampler_position"] = static_cast<double>(state.sampler.position);
  numbers["skipped_steps"] = static_cast<double>(state.skipped);
  numbers["best_acc"] = state.best_score;
  numbers["best_step"] = static_cast<double>(state.best_step);
  numbers["train_batch_size"] = static_cast<double>(state.batch_size);
  numbers["use_ratio"] = state.data.use_ratio;
  numbers["use_mutual"] = state.data.use_mutual;
  numbers["ratio_threshold"] = state.data.ratio_threshold;
}

TrainingState get_training_state(const Checkpoint& checkpoint, const std::string& path) {
  TrainingState state;
  const auto seed = checkpoint.metadata.text.find("train_seed");
  OANET_CHECK(seed != checkpoint.metadata.text.end(), path,
              ": metadata 'train_seed' is missing; only checkpoints written by `oanet train` "
              "can be resumed");
  state.sampler.seed = parse_seed(seed->second, path);
  state.sampler.epoch = integer(checkpoint, "sampler_epoch", path);
  state.sampler.position = integer(checkpoint, "sampler_position", path);
  state.skipped = integer(checkpoint, "skipped_steps", path);
  state.best_score = number(checkpoint, "best_acc", path);
  state.best_step = integer(checkpoint, "best_step", path, -1);  // -1: no validation yet
  state.batch_size = integer(checkpoint, "train_batch_size", path, 1);
  state.data.use_ratio = static_cast<int>(integer(checkpoint, "use_ratio", path));
  state.data.use_mutual = static_cast<int>(integer(checkpoint, "use_mutual", path));
  state.data.ratio_threshold = number(checkpoint, "ratio_threshold", path);
  return state;
}

void check_resume_compatible(const TrainOptions& options, const Checkpoint& checkpoint,
                             const TrainingState& state, const std::string& path) {
  const ModelConfig& a = options.model;
  const ModelConfig& b = checkpoint.config;
  check_same("net_channels", a.net_channels, b.net_channels, path);
  check_same("clusters", a.clusters, b.clusters, path);
  check_same("net_depth", a.net_depth, b.net_depth, path);
  check_same("iter_num", a.iter_num, b.iter_num, path);
  check_same("side channels", a.side_channels, b.side_channels, path);
  OANET_CHECK(options.seed == state.sampler.seed, "--resume: seed is ", options.seed,
              " but the run in ", path, " used ", state.sampler.seed,
              "; give the same value to continue that run");
  check_same("train_batch_size", static_cast<double>(options.batch_size),
             static_cast<double>(state.batch_size), path);
  check_same("use_ratio", options.data.use_ratio, state.data.use_ratio, path);
  check_same("use_mutual", options.data.use_mutual, state.data.use_mutual, path);
  check_same("ratio_threshold", options.data.ratio_threshold, state.data.ratio_threshold, path);
}

}  // namespace oanet
