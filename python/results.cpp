#include "results.h"

#include <algorithm>
#include <array>
#include <string>

namespace oanet::python {
namespace {

py::array floats(const std::vector<float>& v) {
  py::array_t<float> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::array bools(const std::vector<bool>& v) {
  py::array_t<bool> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::array matrix(const std::array<double, 9>& m) {
  py::array_t<double> a(std::vector<py::ssize_t>{3, 3});
  std::copy(m.begin(), m.end(), a.mutable_data());
  return a;
}

py::array vector3(const std::array<double, 3>& v) {
  py::array_t<double> a(3);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::array points(const std::vector<Point2>& p) {
  py::array_t<float> a(std::vector<py::ssize_t>{static_cast<py::ssize_t>(p.size()), 2});
  float* out = a.mutable_data();
  for (const Point2& q : p) *out++ = q.x, *out++ = q.y;
  return a;
}

py::dict timings_of(const MatcherTimings& t) {
  py::dict d;
  d["features"] = t.features;
  d["matching"] = t.matching;
  d["network"] = t.network;
  d["geometry"] = t.geometry;
  return d;
}

// The geometry fields, shared by both outputs.
template <class Output>
void set_geometry(FilterResult& r, const Output& out) {
  r.inliers = out.inliers;
  r.calibrated = out.calibrated;
  r.E = out.calibrated ? py::object(matrix(out.E)) : py::object(py::none());
  r.F = matrix(out.F);
  r.pose_ok = out.pose_ok;
  r.pose_failure = out.pose_failure;
  r.R = out.pose_ok ? py::object(matrix(out.R)) : py::object(py::none());
  r.t = out.pose_ok ? py::object(vector3(out.t)) : py::object(py::none());
  r.timings = timings_of(out.timings);
}

template <class Result>
std::string describe(const char* name, const Result& r) {
  return std::string(name) + "(" + std::to_string(py::len(r.logits)) + " correspondences, " +
         std::to_string(r.inliers) + " inliers, " +
         (r.calibrated ? (r.pose_ok ? "E, R, t" : "E, no pose") : "F only") + ")";
}

}  // namespace

py::dict FilterResult::to_dict() const {
  py::dict d;
  d["logits"] = logits;
  d["weights"] = weights;
  d["inlier"] = inlier;
  d["ransac_inlier"] = ransac_inlier;
  d["inliers"] = inliers;
  d["calibrated"] = calibrated;
  d["E"] = E;
  d["F"] = F;
  d["pose_ok"] = pose_ok;
  d["pose_failure"] = pose_failure;
  d["R"] = R;
  d["t"] = t;
  d["timings"] = timings;
  return d;
}

py::dict MatchResult::to_dict() const {
  py::dict d = FilterResult::to_dict();
  d["keypoints0"] = keypoints0;
  d["keypoints1"] = keypoints1;
  d["matches"] = matches;
  d["k_source0"] = k_source0;
  d["k_source1"] = k_source1;
  d["checkpoint"] = checkpoint;
  return d;
}

FilterResult filter_result(const FilterOutput& out) {
  FilterResult r;
  r.logits = floats(out.logits);
  r.weights = floats(out.weights);
  r.inlier = bools(out.inlier);
  r.ransac_inlier =
      out.ransac_inlier.empty() ? py::object(py::none()) : py::object(bools(out.ransac_inlier));
  set_geometry(r, out);
  return r;
}

MatchResult match_result(const MatchOutput& out, bool ransac) {
  MatchResult r;
  const std::size_t m = out.matches.size();
  std::vector<float> logits(m), weights(m);
  std::vector<bool> inlier(m), ransac_inlier(m);
  py::array_t<std::int32_t> pairs(std::vector<py::ssize_t>{static_cast<py::ssize_t>(m), 2});
  std::int32_t* index = pairs.mutable_data();
  for (std::size_t i = 0; i < m; ++i) {
    const Match& match = out.matches[i];
    *index++ = match.index0, *index++ = match.index1;
    logits[i] = match.logit;
    weights[i] = match.weight;
    inlier[i] = match.inlier;
    ransac_inlier[i] = match.ransac_inlier;
  }
  r.logits = floats(logits);
  r.weights = floats(weights);
  r.inlier = bools(inlier);
  r.ransac_inlier = ransac ? py::object(bools(ransac_inlier)) : py::object(py::none());
  r.keypoints0 = points(out.keypoints0);
  r.keypoints1 = points(out.keypoints1);
  r.matches = std::move(pairs);
  r.k_source0 = out.k_source0;
  r.k_source1 = out.k_source1;
  r.checkpoint = out.checkpoint;
  set_geometry(r, out);
  return r;
}

void bind_results(py::module_& module) {
  py::class_<FilterResult>(module, "FilterResult",
                           "What Matcher.filter returns: per correspondence, in the input's "
                           "order, the network's logit, weight and inlier flag; E/F and the pose.")
      .def_readonly("logits", &FilterResult::logits, "N float32: the last stage's logit")
      .def_readonly("weights", &FilterResult::weights, "N float32: relu(tanh(logit))")
      .def_readonly("inlier", &FilterResult::inlier, "N bool: logit > 0")
      .def_readonly("ransac_inlier", &FilterResult::ransac_inlier,
                    "N bool: RANSAC's epipolar inliers (ransac=True), else None")
      .def_readonly("inliers", &FilterResult::inliers, "the number of inliers (logit > 0)")
      .def_readonly("calibrated", &FilterResult::calibrated, "intrinsics were given")
      .def_readonly("E", &FilterResult::E,
                    "3×3 float64 essential matrix (normalized coordinates, unit norm), or None "
                    "without intrinsics")
      .def_readonly("F", &FilterResult::F,
                    "3×3 float64 fundamental matrix in pixels (p1ᵀ F p0 = 0, unit norm)")
      .def_readonly("pose_ok", &FilterResult::pose_ok, "R and t were recovered")
      .def_readonly("pose_failure", &FilterResult::pose_failure,
                    "why R and t are not a pose (no motion, too few points in front of both "
                    "cameras), or '' when pose_ok")
      .def_readonly("R", &FilterResult::R, "3×3 float64 rotation, X1 = R X0 + t, or None")
      .def_readonly("t", &FilterResult::t, "3 float64 unit translation, or None")
      .def_readonly("timings", &FilterResult::timings,
                    "milliseconds: features, matching, network, geometry")
      .def("to_dict", &FilterResult::to_dict, "every attribute in a dict")
      .def("__repr__", [](const FilterResult& r) { return describe("FilterResult", r); });
  py::class_<MatchResult, FilterResult>(module, "MatchResult",
                                        "What Matcher.match returns: the keypoints, the matches "
                                        "the network saw, and per match what FilterResult has.")
      .def_readonly("keypoints0", &MatchResult::keypoints0, "K0×2 float32, pixels of image0")
      .def_readonly("keypoints1", &MatchResult::keypoints1, "K1×2 float32, pixels of image1")
      .def_readonly("matches", &MatchResult::matches,
                    "M×2 int32: each match's indices into keypoints0 and keypoints1")
      .def_readonly("k_source0", &MatchResult::k_source0,
                    "where image0's K came from: given, exif, prior (f = 1.2·max(w, h)) or none "
                    "(a fundamental-mode model: F alone)")
      .def_readonly("k_source1", &MatchResult::k_source1, "the same for image1")
      .def_readonly("checkpoint", &MatchResult::checkpoint,
                    "the checkpoint that ran: Matcher.checkpoint, or without a checkpoint given, "
                    "for a pair without both K, the fundamental-mode model shipped beside the "
                    "default (as `oanet match`)")
      .def("to_dict", &MatchResult::to_dict, "every attribute in a dict")
      .def("__repr__", [](const MatchResult& r) { return describe("MatchResult", r); });
}

}  // namespace oanet::python
