// A COLMAP reconstruction as training data (`oanet dump --colmap`): the selected pairs as a
// pairs file (38 tokens: K the pinhole part of each image's camera in the project's pixels,
// T_0to1 from the two poses), and the published dump of those pairs made by the real-pair dump
// path, with every SIFT keypoint undistorted by its image's camera before it is normalized by
// that K, so that the ground-truth E holds for it. With a distorted camera (SIMPLE_RADIAL, RADIAL,
// OPENCV) the pairs file's K is therefore that of the undistorted image, and is right for the
// stored (distorted) images only together with the camera's distortion.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "host/colmap/pair_selection.h"
#include "host/colmap/reconstruction.h"
#include "host/data/pairs_file.h"
#include "host/data/real_pair_dump.h"

namespace oanet {

// The pairs-file entries of |pairs| (line i + 1 for pairs[i]).
std::vector<PairEntry> colmap_pair_entries(const Reconstruction& model,
                                           const std::vector<SelectedPair>& pairs);

// The dump path's keypoint hook for |model|: each image's keypoints to where a distortion-free
// camera with intrinsics_matrix(camera) would have seen them. Throws oanet::Error naming the
// image when its size is not its camera's (another resolution than COLMAP reconstructed) or a
// keypoint cannot be undistorted. |model| must outlive the function.
KeypointTransform undistort_keypoints(const Reconstruction& model);

struct ColmapDumpSummary {
  std::int64_t pairs = 0;  // selected, and written to the pairs file
  DumpSummary dump;
};

// Selects pairs of |model| by |selection|, writes their pairs file to |pairs_path| (atomically)
// and their dump to |output|. Throws oanet::Error when no pair passes the rules (saying how many
// pairs share any point, to help set them).
ColmapDumpSummary write_colmap_dataset(
    const Reconstruction& model, const PairSelectionOptions& selection,
    const std::string& images_dir, const std::string& output, const std::string& pairs_path,
    const SiftOptions& sift, const std::function<void(std::int64_t, std::int64_t)>& progress);

}  // namespace oanet
