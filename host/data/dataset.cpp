#include "host/data/dataset.h"

#include "base/error.h"
#include "host/core/hdf5_probe.h"
#include "host/data/dump_file.h"
#include "host/data/fundamental_sample.h"
#include "host/data/pose_labels.h"
#include "host/data/virtual_points.h"
#include "host/geometry/fundamental.h"

namespace oanet {
namespace {

bool keep(const PairRecord& r, const DataOptions& o, std::int64_t i) {
  // numpy compares the float32 ratios with 0.8 in float32: so do we.
  if (o.use_ratio == 1 && !(r.ratios[i] < static_cast<float>(o.ratio_threshold))) return false;
  if (o.use_mutual == 1 && !(r.mutuals[i] > 0.5f)) return false;
  return true;
}

}  // namespace

void DataOptions::validate() const {
  OANET_CHECK(use_ratio >= 0 && use_ratio <= 2, "use_ratio must be 0 (ignore), 1 (filter) or ",
              "2 (side channel), got ", use_ratio);
  OANET_CHECK(use_mutual >= 0 && use_mutual <= 2, "use_mutual must be 0 (ignore), 1 (filter) ",
              "or 2 (side channel), got ", use_mutual);
}

Sample make_sample(const PairRecord& r, const DataOptions& o, std::int64_t index,
                   const std::string& where) {
  Sample s;
  s.index = index;
  s.side_channels = o.side_channels();
  for (std::int64_t i = 0; i < r.points; ++i) {
    if (!keep(r, o, i)) continue;
    s.xs.insert(s.xs.end(), r.xs.begin() + 4 * i, r.xs.begin() + 4 * i + 4);
    s.ys.push_back(r.ys[i]);
    s.source_rows.push_back(i);
    s.ratios.push_back(r.ratios[i]);
    if (o.use_ratio == 2) s.sides.push_back(r.ratios[i]);
    if (o.use_mutual == 2) s.sides.push_back(r.mutuals[i]);
  }
  s.points = static_cast<std::int64_t>(s.ys.size());
  OANET_CHECK(s.points >= kMinCorrespondences, where, ", field 'xs': only ", s.points, " of ",
              r.points, " correspondences pass the ratio/mutual filter (use_ratio ", o.use_ratio,
              ", use_mutual ", o.use_mutual, "), at least ", kMinCorrespondences,
              " are needed: drop the pair or relax the filter");
  s.R = r.R;
  s.t = r.t;
  std::array<double, 9> R{};
  std::array<double, 3> t{};
  for (int k = 0; k < 9; ++k) R[k] = r.R[k];
  for (int k = 0; k < 3; ++k) t[k] = r.t[k];
  Matrix3x3 E{};
  try {
    E = unit_essential(R, t);
  } catch (const Error& e) {
    throw Error(where + ", field 'ts': " + e.what());
  }
  if (has_intrinsics(r)) {
    const PairFrames k = pair_intrinsics(r, where);
    s.intrinsics = PairIntrinsics{k.K1, k.K2};
  }
  if (o.use_fundamental) {
    // The published loader normalises over the points that pass the filter (§5.3).
    PairFrames frames = pair_intrinsics(r, where);
    to_hartley_frames(s.xs, frames, where);
    s.virt = virtual_correspondences(network_fundamental_from_essential(E, frames));
    s.frames = frames;
  } else {
    s.virt = virtual_correspondences(E);
  }
  return s;
}

namespace {

// The dump at |path|, open. Without a checksum, every pair is first read in a child process
// (host/core/hdf5_probe.h), as training and eval will read them here.
Hdf5File open_dump(const std::string& path) {
  if (!has_checksum(path))
    read_in_child(path, [&] {
      const Hdf5File file(path, Hdf5File::Mode::kRead);
      for (std::int64_t i = 0, n = dump_pair_count(file); i < n; ++i) read_pair_record(file, i);
    });
  return Hdf5File(path, Hdf5File::Mode::kRead);
}

}  // namespace

Dataset::Dataset(const std::string& path, DataOptions options)
    : file_(open_dump(path)), options_(options) {
  options_.validate();
  size_ = dump_pair_count(file_);
}

PairRecord Dataset::record(std::int64_t index) const {
  OANET_CHECK(index >= 0 && index < size_, file_.path(), ": pair ", index,
              " does not exist (the file holds ", size_, " pairs)");
  return read_pair_record(file_, index);
}

Sample Dataset::pair(std::int64_t index) const {
  return make_sample(record(index), options_, index,
                     file_.path() + ": pair " + std::to_string(index));
}

}  // namespace oanet
