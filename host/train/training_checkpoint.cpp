#include "host/train/training_checkpoint.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "base/error.h"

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

// Keys of training file |i|: file 0 keeps the names of single-file checkpoints.
std::string file_key(const char* name, std::size_t i) {
  return i == 0 ? std::string(name) : std::string(name) + "_" + std::to_string(i);
}

void check_same(const std::string& option, double ours, double theirs, const std::string& path) {
  OANET_CHECK(ours == theirs, "--resume: ", option, " is ", ours, " but the run in ", path,
              " used ", theirs, "; give the same value to continue that run");
}

void check_same_option(const char* use, const char* option, double ours, double theirs,
                       const std::string& path) {
  OANET_CHECK(ours == theirs, use, ": ", option, " is ", ours, " but the model in ", path, " has ",
              theirs, "; give the model's value");
}

}  // namespace

void put_training_state(const TrainingState& state, Checkpoint& checkpoint) {
  auto& numbers = checkpoint.metadata.numbers;
  // 64-bit seeds do not fit a double exactly: stored as text.
  checkpoint.metadata.text["train_seed"] = std::to_string(state.seed);
  for (std::size_t i = 0; i < state.sampler.sources.size(); ++i) {
    numbers[file_key("sampler_epoch", i)] = static_cast<double>(state.sampler.sources[i].epoch);
    numbers[file_key("sampler_position", i)] =
        static_cast<double>(state.sampler.sources[i].position);
  }
  numbers["sampler_draws"] = static_cast<double>(state.sampler.draws);
  numbers["train_files"] = static_cast<double>(state.sampler.sources.size());
  for (std::size_t i = 0; i < state.train_weights.size(); ++i)
    numbers[file_key("train_weight", i)] = state.train_weights[i];
  for (std::size_t i = 0; i < state.train_sizes.size(); ++i)
    numbers[file_key("train_pairs", i)] = static_cast<double>(state.train_sizes[i]);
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
  state.seed = parse_seed(seed->second, path);
  // Checkpoints of single-file runs before mixtures existed have no train_files or draws.
  const auto& numbers = checkpoint.metadata.numbers;
  const std::size_t files = numbers.count("train_files")
                                ? static_cast<std::size_t>(integer(checkpoint, "train_files", path))
                                : 1;
  OANET_CHECK(files >= 1 && files <= kMaxTrainFiles, path, ": metadata 'train_files' is ", files,
              ", expected 1 to ", kMaxTrainFiles);
  for (std::size_t i = 0; i < files; ++i) {
    state.sampler.sources.push_back({integer(checkpoint, file_key("sampler_epoch", i), path),
                                     integer(checkpoint, file_key("sampler_position", i), path)});
    const std::string weight = file_key("train_weight", i), pairs = file_key("train_pairs", i);
    if (numbers.count(weight)) state.train_weights.push_back(number(checkpoint, weight, path));
    if (numbers.count(pairs)) state.train_sizes.push_back(integer(checkpoint, pairs, path));
  }
  state.sampler.draws =
      numbers.count("sampler_draws") ? integer(checkpoint, "sampler_draws", path) : 0;
  state.skipped = integer(checkpoint, "skipped_steps", path);
  state.best_score = number(checkpoint, "best_acc", path);
  state.best_step = integer(checkpoint, "best_step", path, -1);  // -1: no validation yet
  state.batch_size = integer(checkpoint, "train_batch_size", path, 1);
  state.data.use_ratio = static_cast<int>(integer(checkpoint, "use_ratio", path));
  state.data.use_mutual = static_cast<int>(integer(checkpoint, "use_mutual", path));
  state.data.ratio_threshold = number(checkpoint, "ratio_threshold", path);
  return state;
}

void check_same_model(const ModelConfig& a, const ModelConfig& b, const std::string& path,
                      const char* use) {
  check_same_option(use, "net_channels", a.net_channels, b.net_channels, path);
  check_same_option(use, "clusters", a.clusters, b.clusters, path);
  check_same_option(use, "net_depth", a.net_depth, b.net_depth, path);
  check_same_option(use, "iter_num", a.iter_num, b.iter_num, path);
  check_same_option(use, "side channels", a.side_channels, b.side_channels, path);
  check_same_option(use, "use_fundamental", a.use_fundamental, b.use_fundamental, path);
}

void check_resume_compatible(const TrainOptions& options,
                             const std::vector<std::int64_t>& train_sizes,
                             const Checkpoint& checkpoint, const TrainingState& state,
                             const std::string& path) {
  check_same_model(options.model, checkpoint.config, path, "--resume");
  OANET_CHECK(options.seed == state.seed, "--resume: seed is ", options.seed, " but the run in ",
              path, " used ", state.seed, "; give the same value to continue that run");
  check_same("train_batch_size", static_cast<double>(options.batch_size),
             static_cast<double>(state.batch_size), path);
  check_same("use_ratio", options.data.use_ratio, state.data.use_ratio, path);
  check_same("use_mutual", options.data.use_mutual, state.data.use_mutual, path);
  check_same("ratio_threshold", options.data.ratio_threshold, state.data.ratio_threshold, path);
  check_same("the number of --data files", static_cast<double>(options.train_sets.size()),
             static_cast<double>(state.sampler.sources.size()), path);
  for (std::size_t i = 0; i < state.train_weights.size(); ++i)
    check_same("the weight of --data " + options.train_sets[i].path, options.train_sets[i].weight,
               state.train_weights[i], path);
  for (std::size_t i = 0; i < state.train_sizes.size(); ++i)
    check_same("the pair count of --data " + options.train_sets[i].path,
               static_cast<double>(train_sizes[i]), static_cast<double>(state.train_sizes[i]),
               path);
}

}  // namespace oanet
