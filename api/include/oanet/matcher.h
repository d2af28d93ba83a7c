// oanet::Matcher, the installed library's API (find_package(oanet_vk) → oanet_vk::oanet): load an
// OANet checkpoint, choose the device and precision, and match two images, two sets of
// keypoints with descriptors, or putative correspondences. It runs the same pipeline as
// `oanet match` (README.md, docs/matching.md): per match the network's logit, weight
// relu(tanh(logit)) and inlier flag (logit > 0); E and F, and R, t by recoverPose when the
// intrinsics are known. Only the standard library appears here; the implementation is private.
#pragma once
#include <array>
#include <cstddef>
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

struct Point2 {
  float x = 0, y = 0;  // pixels, origin top-left, pixel centres at integers
};

struct CameraIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
};

struct MatcherOptions {
  std::string checkpoint;       // .h5 checkpoint; empty: the default model (none ships yet)
  std::string device = "auto";  // auto (Vulkan when usable, else the CPU) | vulkan | cpu
  std::string precision;        // Vulkan: fast (default) | exact | half; CPU: float; empty: default
  int features = 2000;          // SIFT keypoints per image (match_images)
  int max_size = 0;             // > 0: SIFT on images downscaled to this longer side
  int use_ratio = -1;           // 0 ignore, 1 filter, 2 side channel; -1: as trained
  int use_mutual = -1;          // the same for the mutual check
  bool ransac = false;          // E by RANSAC on the network's inliers
  double ransac_threshold = 0.001;  // normalized image units (published)
  double ransac_probability = 0.999;
  int ransac_iterations = 1000;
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

struct Match {
  int index0 = 0, index1 = 0;  // into MatchOutput::keypoints0 / keypoints1
  float logit = 0;
  float weight = 0;            // relu(tanh(logit))
  bool inlier = false;         // logit > 0
  bool ransac_inlier = false;  // with MatcherOptions::ransac
};

struct MatchOutput {
  std::vector<Point2> keypoints0, keypoints1;
  std::vector<Match> matches;     // those the network saw (after a use_ratio/use_mutual filter)
  std::size_t inliers = 0;
  bool calibrated = false;        // intrinsics given: E, R, t are set
  std::array<double, 9> E{};      // row-major, normalized coordinates, unit norm
  std::array<double, 9> F{};      // row-major, pixels: p1ᵀ F p0 = 0, unit norm
  bool pose_ok = false;           // R, t recovered
  std::array<double, 9> R{};      // X1 = R X0 + t, row-major
  std::array<double, 3> t{};      // unit
};

class Matcher {
 public:
  // Loads the checkpoint and opens the device. Throws MatcherError.
  explicit Matcher(const MatcherOptions& options);
  ~Matcher();
  Matcher(Matcher&&) noexcept;
  Matcher& operator=(Matcher&&) noexcept;

  // What runs the network (device and precision).
  const std::string& device() const;

  // |K0|, |K1|: both or neither (fundamental mode). Throws MatcherError (a bad image, fewer than
  // 8 matches, …).
  MatchOutput match_images(const std::string& image0, const std::string& image1,
                           const std::optional<CameraIntrinsics>& K0 = std::nullopt,
                           const std::optional<CameraIntrinsics>& K1 = std::nullopt);
  // Every keypoint of |features0| matched to its nearest neighbour in |features1|.
  MatchOutput match_features(const Features& features0, const Features& features1,
                             const std::optional<CameraIntrinsics>& K0 = std::nullopt,
                             const std::optional<CameraIntrinsics>& K1 = std::nullopt);
  MatchOutput match_correspondences(const Correspondences& correspondences,
                                    const std::optional<CameraIntrinsics>& K0 = std::nullopt,
                                    const std::optional<CameraIntrinsics>& K1 = std::nullopt);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace oanet
