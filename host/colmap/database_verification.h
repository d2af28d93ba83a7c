// OANet as COLMAP's geometric verification: every matched pair of a feature database through
// the match pipeline (host/match: the model's filter and side channels, its E or F, the pose),
// and the result written to `two_view_geometries` in one transaction, where COLMAP's mapper reads
// it. Per pair:
//   inliers   the matches with logit > 0; with MatchSettings::ransac, every match within
//             max_error pixels (Sampson distance) of the E that RANSAC found on those (at the
//             published threshold, which gives the more accurate E): the network picks RANSAC's
//             sample and the geometry decides which matches agree with it, as in COLMAP's own
//             verification (RANSAC's inliers among the network's alone are too few for the
//             mapper's initial pair with a weak model)
//   config    CALIBRATED with E, F and the pose where both cameras have a focal length prior,
//             else UNCALIBRATED with F (COLMAP's rule); UNDEFINED and no inliers when fewer than
//             8 matches pass the model's filter or fewer than min_inliers are inliers (what
//             COLMAP writes for a pair it could not verify)
//   F         in COLMAP's pixels, of the undistorted keypoints (exact for the undistorted
//             cameras COLMAP creates; its own F is on the raw keypoints)
// The network's input is the pinhole K of each camera, which for a camera without a prior is
// COLMAP's initial guess (1.2·max(width, height)): an essential-mode model then sees
// approximately normalized points, and the pair is written UNCALIBRATED with F only.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "host/colmap/colmap_database.h"
#include "host/colmap/database_pairs.h"
#include "host/core/model_api.h"
#include "host/match/match_pipeline.h"

namespace oanet {

// COLMAP's TwoViewGeometryOptions::min_num_inliers, and its SiftMatching.max_error (pixels).
inline constexpr int kColmapMinInliers = 15;
inline constexpr double kColmapMaxError = 4;

struct VerifyOptions {
  MatchSettings settings;  // filters: the model's use_ratio / use_mutual; ransac
  bool overwrite = false;  // replace the pairs' existing rows (else they are kept, unverified)
  int min_inliers = kColmapMinInliers;
  double max_error = kColmapMaxError;  // ransac: the inliers' pixels (over the mean focal)
  int batch = 16;                      // pairs of equal N per forward, at most
};

struct VerifySummary {
  std::int64_t pairs = 0;          // rows of `matches`
  std::int64_t kept = 0;           // pairs left alone: they had a row and overwrite was off
  std::int64_t verified = 0;       // rows written with inliers (CALIBRATED or UNCALIBRATED)
  std::int64_t calibrated = 0;     // of those, CALIBRATED
  std::int64_t unverified = 0;     // rows written UNDEFINED (too few matches or inliers)
  std::int64_t inliers = 0;        // over the verified rows
  std::int64_t matches = 0;        // the putative matches of every pair run through the network
  std::int64_t network_pairs = 0;  // pairs through the network
  std::int64_t forwards = 0;       // network forwards (batches)
  double network_seconds = 0;      // wall time of the forwards alone
  // The first forward also builds the backend's pipelines (on lavapipe: compiles every kernel)
  // and sizes its buffers: the rate of a large database is that of the forwards after it.
  double first_forward_seconds = 0;
  std::int64_t first_forward_pairs = 0;
  double seconds = 0;  // everything, reading and writing included
};

// The row the verification writes for one pair from the pipeline's result.
TwoViewGeometry two_view_geometry_of(const DatabasePair& pair, const MatchResult& result,
                                     const VerifyOptions& options);

// Verifies every pair of |db| (opened read-write) with |model| and commits once at the end; any
// error rolls everything back and rethrows. Throws before anything is written when the model's
// side channels need descriptors an image lacks (check_descriptors_for_side_channels).
// |progress| (may be empty) gets (pairs done, pairs to do), first with none done.
VerifySummary verify_database(ModelBackend& model, ColmapDatabase& db, const VerifyOptions& options,
                              const std::function<void(std::int64_t, std::int64_t)>& progress);

}  // namespace oanet
