// Helpers for the training tests: a temporary run folder with small synthetic train/val sets,
// a small model configuration that trains in seconds on 2 cores, and the CPU backend.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include "host/data/synthetic_pairs.h"
#include "host/reference/cpu_backend.h"
#include "host/train/train_options.h"

namespace oanet::test {

// A fresh folder under the system temp folder, unique per test; removed with the object.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("oanet_train_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline void write_synthetic(const std::string& path, std::int64_t pairs, std::int64_t points,
                            std::uint64_t seed) {
  SynthOptions o;
  o.pairs = pairs;
  o.points = points;
  o.min_points = points * 3 / 4;
  o.outlier_min = 0.3;  // enough inliers that a few hundred steps can learn the geometry
  o.outlier_max = 0.7;
  o.seed = seed;
  write_synthetic_dataset(o, path, {});
}

// Train/val sets in |dir| and options for a two-stage model of depth 4, C = 16, K = 8.
inline TrainOptions small_run(const TempDir& dir, std::int64_t train_pairs = 48,
                              std::int64_t points = 96) {
  TrainOptions o;
  o.train_sets = {{dir.file("train.h5")}};
  o.val_path = dir.file("val.h5");
  o.out_dir = dir.file("run");
  write_synthetic(o.train_sets[0].path, train_pairs, points, 11);
  write_synthetic(o.val_path, 12, points, 12);
  o.model.net_channels = 16;
  o.model.clusters = 8;
  o.model.net_depth = 4;
  o.batch_size = 4;
  o.iterations = 6;
  o.val_interval = 3;
  o.save_interval = 3;
  o.loss.loss_essential_init_iter = 2;  // both loss terms are exercised
  return o;
}

inline std::unique_ptr<ModelBackend> cpu_backend(const TrainOptions& o) {
  return std::make_unique<reference::CpuBackend>(o.model);
}

}  // namespace oanet::test
