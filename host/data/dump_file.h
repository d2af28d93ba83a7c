// Reading and writing the published OANet HDF5 dump layout (§5.4): 12 groups, one float32
// dataset per pair named by its decimal index, so the published YFCC100M/SUN3D dumps load as they
// are and our dumps load in the published code.
#pragma once
#include <cstdint>
#include <string>

#include "base/atomic_file.h"
#include "host/core/hdf5_file.h"
#include "host/data/pair_record.h"

namespace oanet {

// The published loader rejects nothing; we reject a pair with fewer correspondences than the
// eight-point step needs.
inline constexpr std::int64_t kMinCorrespondences = 8;

// What a dump of |pairs| pairs of |points| correspondences takes: 7 float32 values a
// correspondence and at most kDumpPairOverhead bytes of HDF5 headers and links a pair (4.5-5.9 KB
// measured at 8-300 points, docs/reliability.md). DumpWriter holds the whole file in memory until
// commit(), and twice that while it writes it.
inline constexpr double kDumpPairOverhead = 8192;
inline double dump_file_bytes(double pairs, double points) {
  return pairs * (28 * points + kDumpPairOverhead);
}

// Writes pairs "0", "1", … in order into a new dump that replaces |path| on commit(). Until then
// the pairs go to a temporary, so a failure never truncates an existing dump; destroyed
// uncommitted, the writer leaves |path| as it was.
class DumpWriter {
 public:
  explicit DumpWriter(const std::string& path);
  // Throws oanet::Error if |pair| is inconsistent (field sizes that disagree with pair.points).
  void append(const PairRecord& pair);
  std::int64_t size() const { return count_; }
  // Flushes and closes the dump and renames it over |path|; nothing may be appended after.
  void commit();

 private:
  AtomicFile output_;
  Hdf5File file_;  // on output_.temporary()
  std::int64_t count_ = 0;
};

// Number of pairs: every group must exist and hold the same number of datasets.
std::int64_t dump_pair_count(const Hdf5File& file);

// Reads pair |index| and validates it. Accepted shapes (those the published loader accepts):
// xs 1×N×4; ys N×1 (or N×2 as CNe wrote it: column 0 is used); Rs 3×3; ts 3×1 or 3; ratios and
// mutuals N elements (N, N×1 or 1×N); cx/cy 1 element; f 2 elements ((2,) or (1,2)).
// Errors (oanet::Error, naming the file, the pair and the field): a missing group or dataset, a
// wrong shape, NaN/Inf in xs, Rs, ts, ratios or mutuals, NaN in ys (+Inf is a legal "far"
// distance), fewer than kMinCorrespondences points.
PairRecord read_pair_record(const Hdf5File& file, std::int64_t index);

}  // namespace oanet
