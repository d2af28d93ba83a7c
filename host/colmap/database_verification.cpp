#include "host/colmap/database_verification.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "base/error.h"
#include "host/data/dump_file.h"
#include "host/eval/pose_error.h"

namespace oanet {
namespace {

using Clock = std::chrono::steady_clock;

// Pairs prepared at a time: bounds the memory of a large database, and still gathers pairs of
// equal N into one forward.
constexpr std::size_t kChunkPairs = 512;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// x_project = S·x_colmap with S = [1 0 −½; 0 1 −½; 0 0 1] (camera_model.h), so F_colmap = Sᵀ F S.
Matrix3x3 colmap_pixel_fundamental(const Matrix3x3& F) {
  const double o = -kColmapPixelOffset;
  const Matrix3x3 S = {1, 0, o, 0, 1, o, 0, 0, 1};
  Matrix3x3 FS{}, out{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) FS[r * 3 + c] += F[r * 3 + k] * S[k * 3 + c];
  double norm = 0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < 3; ++k) out[r * 3 + c] += S[k * 3 + r] * FS[k * 3 + c];
      norm += out[r * 3 + c] * out[r * 3 + c];
    }
  for (double& v : out) v /= std::sqrt(norm);
  return out;
}

// What the model's filter and side channels take from the descriptors, for the refusal.
std::string descriptor_inputs(const DataOptions& o) {
  if (o.use_ratio != 0 && o.use_mutual != 0) return "the ratio and the mutual flag";
  return o.use_ratio != 0 ? "the ratio" : "the mutual flag";
}

// RANSAC's own inlier criterion (OpenCV's essential-matrix RANSAC): the Sampson distance of a
// normalized correspondence (x1, y1, x2, y2) to E.
double sampson_distance(const Matrix3x3& E, const float* x) {
  const double a[3] = {x[0], x[1], 1}, b[3] = {x[2], x[3], 1};
  double Ea[3] = {0, 0, 0}, Etb[3] = {0, 0, 0}, bEa = 0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      Ea[r] += E[r * 3 + c] * a[c];
      Etb[c] += E[r * 3 + c] * b[r];
    }
  for (int r = 0; r < 3; ++r) bEa += b[r] * Ea[r];
  return std::abs(bEa) /
         std::sqrt(Ea[0] * Ea[0] + Ea[1] * Ea[1] + Etb[0] * Etb[0] + Etb[1] * Etb[1]);
}

// |pixels| in the pair's normalized units (over the mean focal length of its cameras).
double normalized_error(const DatabasePair& pair, double pixels) {
  const CameraPair& c = pair.cameras;
  return pixels / ((c.K0[0] + c.K0[4] + c.K1[0] + c.K1[4]) / 4);
}

TwoViewGeometry unverified(const MatchedPair& p) {
  TwoViewGeometry g;
  g.image_id1 = p.image_id1;
  g.image_id2 = p.image_id2;
  return g;
}

}  // namespace

TwoViewGeometry two_view_geometry_of(const DatabasePair& pair, const MatchResult& result,
                                     const VerifyOptions& options) {
  TwoViewGeometry g;
  g.image_id1 = pair.image_id1;
  g.image_id2 = pair.image_id2;
  const bool ransac = options.settings.ransac;
  if (ransac && !result.pose.ok) return g;  // RANSAC found no E: unverified
  const double threshold = normalized_error(pair, options.max_error);
  for (std::size_t u = 0; u < result.used.size(); ++u) {
    const bool inlier = ransac
                            ? sampson_distance(result.E, &result.calibrated_xs[4 * u]) <= threshold
                            : result.inlier[u];
    if (!inlier) continue;
    const auto m = static_cast<std::size_t>(result.used[u]);
    g.inliers.push_back({static_cast<std::uint32_t>(result.putative.index0[m]),
                         static_cast<std::uint32_t>(result.putative.index1[m])});
  }
  if (static_cast<std::int64_t>(g.inliers.size()) < options.min_inliers) {
    g.inliers.clear();
    return g;
  }
  g.F = colmap_pixel_fundamental(result.F);
  if (!pair.calibrated) {
    g.config = TwoViewConfig::kUncalibrated;
    return g;
  }
  g.config = TwoViewConfig::kCalibrated;
  g.E = result.E;
  if (result.pose.ok) {
    g.qvec = quaternion_from_matrix(result.pose.R);
    g.tvec = result.pose.t;
  }
  return g;
}

VerifySummary verify_database(ModelBackend& model, ColmapDatabase& db, const VerifyOptions& options,
                              const std::function<void(std::int64_t, std::int64_t)>& progress) {
  const auto start = Clock::now();
  OANET_CHECK(options.batch >= 1 && options.min_inliers >= 0 && options.max_error > 0, "batch ",
              options.batch, ", min_inliers ", options.min_inliers, ", max_error ",
              options.max_error,
              ": a batch of at least 1 pair, a non-negative inlier count and "
              "a positive error are needed");
  VerifySummary s;
  const std::vector<MatchedPair> all = db.matched_pairs();
  s.pairs = static_cast<std::int64_t>(all.size());
  const std::set<std::int64_t> existing = db.two_view_geometry_pairs();
  std::vector<MatchedPair> todo;
  for (const MatchedPair& p : all) {
    if (!options.overwrite && existing.count(colmap_pair_id(p.image_id1, p.image_id2)))
      ++s.kept;
    else
      todo.push_back(p);
  }
  const DataOptions& filters = options.settings.filters;
  const bool descriptors = filters.use_ratio != 0 || filters.use_mutual != 0;
  if (descriptors) check_descriptors_for_side_channels(db, todo, descriptor_inputs(filters));

  DatabasePairReader reader(db, descriptors);
  ColmapDatabase::Transaction tx = db.begin_write();
  std::int64_t done = 0;
  const auto total = static_cast<std::int64_t>(todo.size());
  if (progress) progress(0, total);
  const auto write = [&](const TwoViewGeometry& g) {
    tx.put(g, options.overwrite);
    if (g.config == TwoViewConfig::kUndefined) {
      ++s.unverified;
    } else {
      ++s.verified;
      s.calibrated += g.config == TwoViewConfig::kCalibrated;
      s.inliers += static_cast<std::int64_t>(g.inliers.size());
    }
    ++done;
  };
  for (std::size_t first = 0; first < todo.size(); first += kChunkPairs) {
    const std::size_t last = std::min(todo.size(), first + kChunkPairs);
    std::vector<DatabasePair> pairs;
    std::vector<PreparedPair> prepared;
    for (std::size_t i = first; i < last; ++i) {
      if (todo[i].matches < kMinCorrespondences) {
        write(unverified(todo[i]));
        continue;
      }
      DatabasePair pair = reader.read(todo[i]);
      try {
        prepared.push_back(prepare_pair(model.config(), pair.putative, pair.cameras,
                                        options.settings, pair.where));
        pairs.push_back(std::move(pair));
      } catch (const TooFewMatches&) {  // the model's ratio/mutual filter left fewer than 8
        write(unverified(todo[i]));
      }
    }
    // Equal N share a forward: the backends never pad, and padding would change the result.
    // Largest first: a backend sizes its buffers for the largest shape it has seen, so the
    // smaller ones after it allocate nothing.
    std::vector<std::size_t> order(prepared.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return prepared[a].points() > prepared[b].points();
    });
    for (std::size_t i = 0; i < order.size();) {
      std::size_t j = i;
      std::vector<PreparedPair*> group;
      while (j < order.size() && j - i < static_cast<std::size_t>(options.batch) &&
             prepared[order[j]].points() == prepared[order[i]].points())
        group.push_back(&prepared[order[j++]]);
      const auto network_start = Clock::now();
      run_network_batch(model, group, filters.side_channels());
      const double forward_seconds = seconds_since(network_start);
      if (s.forwards == 0) {
        s.first_forward_seconds = forward_seconds;
        s.first_forward_pairs = static_cast<std::int64_t>(group.size());
      }
      s.network_seconds += forward_seconds;
      ++s.forwards;
      s.network_pairs += static_cast<std::int64_t>(group.size());
      s.matches += static_cast<std::int64_t>(group.size()) * group.front()->points();
      for (std::size_t k = i; k < j; ++k) {
        const MatchResult r = finish_pair(std::move(prepared[order[k]]), options.settings);
        write(two_view_geometry_of(pairs[order[k]], r, options));
      }
      if (progress) progress(done, total);
      i = j;
    }
    if (progress) progress(done, total);
  }
  tx.commit();
  s.seconds = seconds_since(start);
  return s;
}

}  // namespace oanet
