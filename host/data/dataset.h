// A dump file opened for training or evaluation: pairs with the ratio/mutual options of the
// published loader applied (core/data.py), plus the virtual points of each pair.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "host/core/hdf5_file.h"
#include "host/core/pair_frames.h"
#include "host/data/pair_record.h"

namespace oanet {

// The ratio test of the published loader: a match passes when its ratio is below this.
inline constexpr double kRatioTestThreshold = 0.8;

// use_ratio / use_mutual: 0 = ignore, 1 = keep only ratio < ratio_threshold / mutual matches,
// 2 = feed as a side channel. Side channels are ordered [ratio, mutual]. The published loader
// supports (0,0) (1,0) (0,1) (0,2) (2,0) (2,2); the other three combinations are well defined
// (filter by the 1s, feed the 2s) and accepted here as well.
struct DataOptions {
  int use_ratio = 0;
  int use_mutual = 0;
  double ratio_threshold = kRatioTestThreshold;
  // Fundamental mode (host/data/fundamental_sample.h): xs in the Hartley frames, virtual points
  // on the F of those frames, the frames kept with the sample.
  bool use_fundamental = false;
  // Throws oanet::Error naming the option when a value is not 0, 1 or 2.
  void validate() const;
  int side_channels() const { return (use_ratio == 2) + (use_mutual == 2); }
};

// One pair after filtering, ready for batching.
struct Sample {
  std::int64_t index = 0;          // pair index in the file
  std::int64_t points = 0;         // N after filtering
  std::int64_t side_channels = 0;  // s
  std::vector<float> xs;           // N×4
  std::vector<float> ys;           // N
  std::vector<float> sides;        // N×s
  std::vector<float> ratios;       // N: the dump's ratio of each correspondence, whatever use_ratio
  std::array<float, 9> R{};        // row-major
  std::array<float, 3> t{};        // unit
  std::vector<float> virt;         // kVirtualPoints×4, on the true E
  std::vector<std::int64_t> source_rows;  // N: each correspondence's row in the dump's xs
  // Fundamental mode only: K and T of both images; xs are then in the Hartley frames and virt
  // on the F of those frames.
  std::optional<PairFrames> frames;
  // K of both images where the dump's intrinsics are valid (has_intrinsics), in either mode: the
  // evaluation in pixels (host/eval/fundamental_error.h) needs them.
  std::optional<PairIntrinsics> intrinsics;
};

class Dataset {
 public:
  // Opens |path| read-only and checks that it has the 12 groups with equal pair counts.
  explicit Dataset(const std::string& path, DataOptions options = {});

  std::int64_t size() const { return size_; }
  const std::string& path() const { return file_.path(); }
  const DataOptions& options() const { return options_; }
  int side_channels() const { return options_.side_channels(); }

  // The stored pair, validated (read_pair_record); unfiltered.
  PairRecord record(std::int64_t index) const;
  // The filtered pair with side channels and virtual points (in the fundamental frames with
  // use_fundamental). Throws oanet::Error naming the file, the pair and the field when the pair
  // is invalid, when fewer than 8 correspondences survive the ratio/mutual filter, or when
  // fundamental mode lacks the intrinsics it needs.
  Sample pair(std::int64_t index) const;

 private:
  Hdf5File file_;
  DataOptions options_;
  std::int64_t size_ = 0;
};

// The filtering and side-channel step alone (used by Dataset::pair; |where| names the pair in
// errors).
Sample make_sample(const PairRecord& record, const DataOptions& options, std::int64_t index,
                   const std::string& where);

}  // namespace oanet
