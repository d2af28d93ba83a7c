// oanet::Matcher, the installed library's API (find_package(oanet_vk) → oanet_vk::oanet): load an
// OANet checkpoint, choose the device and precision, and match two images (files or pixels in
// memory), two sets of keypoints with descriptors, or putative correspondences, or run the
// network alone on the caller's own correspondences (filter). It runs the same pipeline as
// `oanet match` (README.md, docs/matching.md): per match the network's logit, weight
// relu(tanh(logit)) and inlier flag (logit > 0); E and F, and R, t by recoverPose when the
// intrinsics are known. Only the standard library appears here; the implementation is private.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace oanet {

// Every error of the library: a bad file, image, option or input, or no usable device. The
// message names the input and what to do.
class MatcherError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The MatcherError of a device fault: no usable Vulkan device, a lost device, a failed submission
// or device memory allocation. Every other MatcherError is about an input or option.
class MatcherDeviceError : public MatcherError {
 public:
  using MatcherError::MatcherError;
};

struct Point2 {
  float x = 0, y = 0;  // pixels, origin top-left, pixel centres at integers
};

struct CameraIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
};

// The defaults are those of `oanet match` (docs/matching.md): the constructor reads them from the
// definitions its options are bound to.
struct MatcherOptions {
  MatcherOptions();
  std::string checkpoint;  // .h5 checkpoint; empty: the default model (as oanet match)
  std::string device;      // auto (Vulkan when usable, else the CPU; the default) | vulkan | cpu
  // Vulkan: fast (default) | exact | half; CPU: float (on Vulkan an error: use exact); empty: the
  // device's default
  std::string precision;
  int features;             // SIFT keypoints per image (match_images)
  int max_size;             // > 0: SIFT on images downscaled to this longer side; 0: full size
  int use_ratio;            // 0 ignore, 1 filter, 2 side channel; -1: as trained (the default)
  int use_mutual;           // the same for the mutual check
  bool ransac;              // E by RANSAC on the network's inliers
  double ransac_threshold;  // normalized image units (the published value)
  double ransac_probability;
  int ransac_iterations;
};

// Keypoints and their descriptors (row-major, one row of |descriptor_size| floats per keypoint,
// compared by L2 distance).
struct Features {
  std::vector<Point2> keypoints;
  std::vector<float> descriptors;
  int descriptor_size = 128;
};

// Putative correspondences point0[i] ↔ point1[i], with the side information the model may need
// (empty: not known; a model trained with use_ratio or use_mutual needs it).
struct Correspondences {
  std::vector<Point2> points0, points1;
  std::vector<float> ratio;   // nearest / second-nearest descriptor distance
  std::vector<float> mutual;  // 1: mutual nearest neighbours, 0: not
};

// An 8-bit image in memory, borrowed for the call: |height| rows of |width| pixels of |channels|
// bytes, packed (no padding between rows). 3 channels are in OpenCV's order, BGR, as
// `oanet match` reads image files; 1 channel is grey.
struct ImageView {
  const std::uint8_t* pixels = nullptr;
  int width = 0, height = 0;
  int channels = 3;
};

// The caller's own putative correspondences for Matcher::filter: row i of |xy| is
// (x0, y0, x1, y1), pixels of image 0 and image 1. |side| holds the side channels the model
// takes, Matcher::side_channels() values per row in that order (the nearest / second-nearest
// descriptor distance ratio, the mutual-nearest-neighbour flag 1 or 0); empty for a model
// without.
struct FilterInput {
  std::vector<float> xy;                   // N×4, row-major
  std::vector<float> side;                 // N×side_channels().size(), row-major
  std::optional<CameraIntrinsics> K0, K1;  // both (E, R, t) or neither (fundamental mode)
};

struct MatcherTimings {  // milliseconds
  double features = 0;   // loading and SIFT, both images
  double matching = 0;   // nearest neighbours, ratio, mutual
  double network = 0;    // the forward this pair ran in (shared by the pairs of a batch)
  double geometry = 0;   // E/F, RANSAC, recoverPose
};

// The network on a FilterInput: one value per row, in the input's order.
struct FilterOutput {
  std::vector<float> logits;
  std::vector<float> weights;       // relu(tanh(logit))
  std::vector<bool> inlier;         // logit > 0
  std::vector<bool> ransac_inlier;  // with MatcherOptions::ransac; else empty
  std::size_t inliers = 0;
  bool calibrated = false;    // intrinsics given: E, R, t are set
  std::array<double, 9> E{};  // as MatchOutput
  std::array<double, 9> F{};
  bool pose_ok = false;
  std::string pose_failure;  // as MatchOutput
  std::array<double, 9> R{};
  std::array<double, 3> t{};
  MatcherTimings timings;  // network and geometry
};

struct Match {
  int index0 = 0, index1 = 0;  // into MatchOutput::keypoints0 / keypoints1
  float logit = 0;
  float weight = 0;            // relu(tanh(logit))
  bool inlier = false;         // logit > 0
  bool ransac_inlier = false;  // with MatcherOptions::ransac
};

struct MatchOutput {
  std::vector<Point2> keypoints0, keypoints1;
  std::vector<Match> matches;  // those the network saw (after a use_ratio/use_mutual filter)
  std::size_t inliers = 0;
  bool calibrated = false;  // intrinsics known: E, R, t are set
  // Where each image's K came from: "given", "exif" (match_images on a file with a usable EXIF
  // focal), "prior" (f = 1.2·max(w, h) at the centre, as COLMAP's; an essential-mode model
  // without a K) or "none" (a fundamental-mode model without a K: F alone).
  std::string k_source0, k_source1;
  std::array<double, 9> E{};  // row-major, normalized coordinates, unit norm
  std::array<double, 9> F{};  // row-major, pixels: p1ᵀ F p0 = 0, unit norm
  bool pose_ok = false;       // R, t recovered
  std::string pose_failure;   // why not (no motion, too few points in front of the cameras)
  std::array<double, 9> R{};  // X1 = R X0 + t, row-major
  std::array<double, 3> t{};  // unit
  // The checkpoint that ran: Matcher::checkpoint(), or, without MatcherOptions::checkpoint, for a
  // pair without both K, the fundamental-mode model shipped beside the default (as oanet match)
  std::string checkpoint;
  MatcherTimings timings;
};

// Not for concurrent use: the calls on one Matcher must not overlap (each holds the model's
// device buffers while it runs); different Matchers may run on different threads at once.
class Matcher {
 public:
  // Loads the checkpoint and opens the device. Throws MatcherError. Without
  // MatcherOptions::checkpoint, the match_* calls choose the model as `oanet match` does: a pair
  // where an image has no K (neither given nor from EXIF) runs on the fundamental-mode model
  // shipped beside the default, when one is installed (loaded on the first such pair), every
  // other pair on the default; MatchOutput::checkpoint says which ran.
  explicit Matcher(const MatcherOptions& options);
  ~Matcher();
  Matcher(Matcher&&) noexcept;
  Matcher& operator=(Matcher&&) noexcept;

  // What runs the network (device and precision).
  const std::string& device() const;

  // An image without its K (|K0|, |K1|) takes it from its EXIF, else, with an essential-mode model,
  // from the prior f = 1.2·max(w, h); a fundamental-mode model runs a pair that lacks one on F
  // alone (MatchOutput::k_source0/1 say which). Throws MatcherError (a bad image, fewer than 8
  // matches, …).
  MatchOutput match_images(const std::string& image0, const std::string& image1,
                           const std::optional<CameraIntrinsics>& K0 = std::nullopt,
                           const std::optional<CameraIntrinsics>& K1 = std::nullopt);
  // |image0|, |image1| in memory, as match_images on files that decode to these pixels (without
  // EXIF); errors name them image0 and image1.
  MatchOutput match_images(const ImageView& image0, const ImageView& image1,
                           const std::optional<CameraIntrinsics>& K0 = std::nullopt,
                           const std::optional<CameraIntrinsics>& K1 = std::nullopt);
  // Every keypoint of |features0| matched to its nearest neighbour in |features1|.
  MatchOutput match_features(const Features& features0, const Features& features1,
                             const std::optional<CameraIntrinsics>& K0 = std::nullopt,
                             const std::optional<CameraIntrinsics>& K1 = std::nullopt);
  MatchOutput match_correspondences(const Correspondences& correspondences,
                                    const std::optional<CameraIntrinsics>& K0 = std::nullopt,
                                    const std::optional<CameraIntrinsics>& K1 = std::nullopt);

  // The network of checkpoint() alone on every row of |input| (a use_ratio/use_mutual 1 filter of
  // the model is not applied: filter the rows first), then E/F and the pose as
  // match_correspondences. At least 8 rows.
  FilterOutput filter(const FilterInput& input);
  // filter on each pair, in order, the pairs with the same N through one forward as one batch
  // (one device submission for all of them; the results are those of filter on each).
  std::vector<FilterOutput> filter(const std::vector<FilterInput>& pairs);

  // The side channels the model takes, in FilterInput::side's order: "ratio", "mutual".
  std::vector<std::string> side_channels() const;
  // The checkpoint loaded first (MatcherOptions::checkpoint, or the default model it resolved to);
  // filter and side_channels run on it.
  const std::string& checkpoint() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace oanet
