// The Python results of oanet_vk: FilterResult (Matcher.filter) and MatchResult (Matcher.match,
// a FilterResult with the keypoints and the matches), every array a numpy array the result owns.
#pragma once
#include <oanet/matcher.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

namespace oanet::python {

namespace py = pybind11;

struct FilterResult {
  py::array logits;          // N float32, per correspondence (match) in order
  py::array weights;         // N float32, relu(tanh(logit))
  py::array inlier;          // N bool, logit > 0
  py::object ransac_inlier;  // N bool with ransac=True, else None
  std::size_t inliers = 0;   // inlier.sum()
  bool calibrated = false;   // intrinsics given: E (and R, t when pose_ok)
  py::object E;              // 3×3 float64, normalized coordinates; None without intrinsics
  py::object F;              // 3×3 float64, pixels: p1ᵀ F p0 = 0
  bool pose_ok = false;
  std::string pose_failure;  // why not pose_ok (no motion, too few points in front); "" when ok
  py::object R, t;   // 3×3 and 3 float64 (X1 = R X0 + t, unit t); None unless pose_ok
  py::dict timings;  // milliseconds: features, matching, network, geometry
  py::dict to_dict() const;
};

struct MatchResult : FilterResult {
  py::array keypoints0, keypoints1;  // K0×2, K1×2 float32, pixels
  py::array matches;                 // M×2 int32: indices into keypoints0, keypoints1
  std::string k_source0, k_source1;  // MatchOutput's: given, exif, prior or none
  std::string checkpoint;            // MatchOutput's: the model that ran
  py::dict to_dict() const;
};

FilterResult filter_result(const FilterOutput& out);
// |ransac|: the matcher ran RANSAC (MatcherOptions::ransac), so ransac_inlier is set.
MatchResult match_result(const MatchOutput& out, bool ransac);

// Adds the two classes to |module|.
void bind_results(py::module_& module);

}  // namespace oanet::python
