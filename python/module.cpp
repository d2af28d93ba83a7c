// The Python module oanet_vk (docs/python.md) on the installed C++ library (oanet/matcher.h):
// devices(), Matcher(...) with match, filter and filter_batch, on numpy arrays. Every keyword
// default of Matcher is the member of a default-constructed oanet::MatcherOptions. The GIL is
// released while the library runs; one Matcher runs one call at a time (its mutex), so it may be
// shared by threads.
#include <oanet/devices.h>
#include <oanet/matcher.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <mutex>
#include <utility>

#include "numpy_inputs.h"
#include "results.h"

namespace oanet::python {
namespace {

// One oanet::Matcher and the lock that keeps its calls from overlapping.
class PyMatcher {
 public:
  explicit PyMatcher(const MatcherOptions& options) : options_(options), matcher_(options) {}

  // |f|(matcher) without the GIL, after the calls before it on this matcher.
  template <class F>
  auto run(F&& f) {
    const py::gil_scoped_release release;
    const std::lock_guard lock(mutex_);
    return f(matcher_);
  }

  const MatcherOptions& options() const { return options_; }
  const Matcher& matcher() const { return matcher_; }

 private:
  MatcherOptions options_;
  std::mutex mutex_;
  Matcher matcher_;
};

// A keyword that may be None, which keeps MatcherOptions' default.
template <class T>
void set_unless_none(T& field, const py::object& value, const char* name) {
  if (value.is_none()) return;
  try {
    field = value.cast<T>();
  } catch (const py::cast_error&) {
    throw py::value_error(std::string(name) + " must be " +
                          (std::is_same_v<T, int> ? "an int" : "a str") + " or None, got " +
                          py::str(py::type::of(value).attr("__name__")).cast<std::string>());
  }
}

std::unique_ptr<PyMatcher> make_matcher(const py::object& checkpoint, const std::string& device,
                                        const py::object& precision, int features,
                                        const py::object& max_size, const py::object& use_ratio,
                                        const py::object& use_mutual, bool ransac,
                                        double ransac_threshold, double ransac_probability,
                                        int ransac_iterations) {
  MatcherOptions o;
  if (!checkpoint.is_none()) {
    const std::optional<std::string> path = path_of(checkpoint);
    if (!path) throw py::value_error("checkpoint must be a path (str or os.PathLike) or None");
    o.checkpoint = *path;
  }
  o.device = device;
  set_unless_none(o.precision, precision, "precision");
  o.features = features;
  set_unless_none(o.max_size, max_size, "max_size");
  set_unless_none(o.use_ratio, use_ratio, "use_ratio");
  set_unless_none(o.use_mutual, use_mutual, "use_mutual");
  o.ransac = ransac;
  o.ransac_threshold = ransac_threshold;
  o.ransac_probability = ransac_probability;
  o.ransac_iterations = ransac_iterations;
  const py::gil_scoped_release release;  // opening a device may tune its matmul (seconds)
  return std::make_unique<PyMatcher>(o);
}

MatchResult match(PyMatcher& self, const py::object& image0, const py::object& image1,
                  const py::object& K0, const py::object& K1) {
  const std::optional<CameraIntrinsics> k0 = intrinsics(K0, "K0"), k1 = intrinsics(K1, "K1");
  const std::optional<std::string> path0 = path_of(image0), path1 = path_of(image1);
  MatchOutput out;
  if (path0 && path1) {
    out = self.run([&](Matcher& m) { return m.match_images(*path0, *path1, k0, k1); });
  } else if (!path0 && !path1) {
    // The arrays (held by image0, image1) are read in place while the call runs.
    const ImageView view0 = image_view(image0, "image0"), view1 = image_view(image1, "image1");
    out = self.run([&](Matcher& m) { return m.match_images(view0, view1, k0, k1); });
  } else {
    throw py::value_error("image0, image1: give two paths or two arrays, not one of each");
  }
  return match_result(out, self.options().ransac);
}

FilterResult filter(PyMatcher& self, const py::object& correspondences, const py::object& K0,
                    const py::object& K1, const py::object& side) {
  const FilterInput in =
      filter_input(correspondences, K0, K1, side, self.matcher().side_channels());
  const FilterOutput out = self.run([&](Matcher& m) { return m.filter(in); });
  return filter_result(out);
}

// |values| (None or a list of one per pair) as one handle per pair.
std::vector<py::object> per_pair(const py::object& values, std::size_t pairs, const char* name) {
  if (values.is_none()) return std::vector<py::object>(pairs, py::none());
  if (!py::isinstance<py::list>(values) && !py::isinstance<py::tuple>(values))
    throw py::value_error(std::string(name) + " must be None or a list of one per pair");
  const auto list = py::reinterpret_borrow<py::sequence>(values);
  if (list.size() != pairs)
    throw py::value_error(std::string(name) + " has " + std::to_string(list.size()) +
                          " entries for " + std::to_string(pairs) + " pairs");
  std::vector<py::object> out;
  for (const py::handle h : list) out.push_back(py::reinterpret_borrow<py::object>(h));
  return out;
}

std::vector<FilterInput> filter_inputs(PyMatcher& self, const py::object& correspondences,
                                       const py::object& K0, const py::object& K1,
                                       const py::object& side) {
  if (!py::isinstance<py::list>(correspondences) && !py::isinstance<py::tuple>(correspondences))
    throw py::value_error("correspondences must be a list of N×4 arrays, one per pair");
  const std::size_t pairs = py::len(correspondences);
  if (pairs == 0) throw py::value_error("correspondences is an empty list");
  const std::vector<py::object> rows = per_pair(correspondences, pairs, "correspondences");
  const std::vector<py::object> k0 = per_pair(K0, pairs, "K0"), k1 = per_pair(K1, pairs, "K1");
  const std::vector<py::object> sides = per_pair(side, pairs, "side");
  std::vector<FilterInput> in;
  in.reserve(pairs);
  for (std::size_t i = 0; i < pairs; ++i)
    in.push_back(filter_input(rows[i], k0[i], k1[i], sides[i], self.matcher().side_channels(),
                              "[" + std::to_string(i) + "]"));
  return in;
}

py::list filter_batch(PyMatcher& self, const py::object& correspondences, const py::object& K0,
                      const py::object& K1, const py::object& side) {
  const std::vector<FilterInput> in = filter_inputs(self, correspondences, K0, K1, side);
  const std::vector<FilterOutput> out = self.run([&](Matcher& m) { return m.filter(in); });
  py::list results;
  for (const FilterOutput& o : out) results.append(filter_result(o));
  return results;
}

// The seconds each of |repeats| calls of the C++ Matcher::filter takes on the converted input:
// what the numpy path's overhead is measured against (python/bench_overhead.py).
std::vector<double> cpp_filter_seconds(PyMatcher& self, const py::object& correspondences,
                                       const py::object& K0, const py::object& K1,
                                       const py::object& side, int repeats) {
  const FilterInput in =
      filter_input(correspondences, K0, K1, side, self.matcher().side_channels());
  return self.run([&](Matcher& m) {
    std::vector<double> seconds;
    for (int i = 0; i < repeats; ++i) {
      const auto start = std::chrono::steady_clock::now();
      m.filter(in);
      seconds.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    return seconds;
  });
}

py::list devices() {
  const std::string document = devices_json();
  const py::object parsed = py::module_::import("json").attr("loads")(document);
  const auto selected = parsed["selected"].cast<std::size_t>();
  py::list out;
  for (const py::handle d : parsed["devices"]) {
    d["selected"] = d["index"].cast<std::size_t>() == selected;
    out.append(d);
  }
  return out;
}

}  // namespace
}  // namespace oanet::python

PYBIND11_MODULE(oanet_vk, m) {
  using namespace oanet;          // NOLINT: the C++ API's types
  using namespace oanet::python;  // NOLINT: the binding's functions
  m.doc() =
      "OANet on any Vulkan device (oanet-vk): match two images, or run the network on "
      "your own correspondences (docs/python.md).";
  // Device faults are oanet_vk.DeviceError (a RuntimeError), every other library error a
  // ValueError; the C++ message is the exception's.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const MatcherDeviceError&) {
      throw;  // to the translator below
    } catch (const MatcherError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  py::register_exception<MatcherDeviceError>(m, "DeviceError", PyExc_RuntimeError);

  bind_results(m);
  m.def("devices", &devices,
        "The Vulkan devices as dicts, the entries of `oanet devices --json` (name, type, driver, "
        "limits, heaps, ...), each with 'selected': the one device='vulkan' runs on "
        "(OANET_DEVICE picks another). DeviceError where no Vulkan device is usable.");

  const MatcherOptions d;  // the defaults
  py::class_<PyMatcher>(m, "Matcher",
                        "An OANet model on a device: Matcher(checkpoint=None, device='auto', ...) "
                        "loads the checkpoint (None: the default model, and for a pair without K "
                        "the fundamental-mode model beside it, as `oanet match`) and opens the "
                        "device. Defaults are those of `oanet match`; None keeps the "
                        "default (precision: the device's, max_size: full size, use_ratio/"
                        "use_mutual: as trained). Calls on one Matcher run one at a time.")
      .def(py::init(&make_matcher), py::arg("checkpoint") = py::none(), py::kw_only(),
           py::arg("device") = d.device, py::arg("precision") = py::none(),
           py::arg("features") = d.features, py::arg("max_size") = py::none(),
           py::arg("use_ratio") = py::none(), py::arg("use_mutual") = py::none(),
           py::arg("ransac") = d.ransac, py::arg("ransac_threshold") = d.ransac_threshold,
           py::arg("ransac_probability") = d.ransac_probability,
           py::arg("ransac_iterations") = d.ransac_iterations)
      .def_property_readonly(
          "device", [](const PyMatcher& s) { return s.matcher().device(); },
          "what runs the network (device and precision)")
      .def_property_readonly(
          "checkpoint", [](const PyMatcher& s) { return s.matcher().checkpoint(); },
          "the checkpoint loaded first (filter runs it; MatchResult.checkpoint: what ran)")
      .def_property_readonly(
          "side_channels", [](const PyMatcher& s) { return s.matcher().side_channels(); },
          "the side channels the model takes, in filter's side order")
      .def("match", &match, py::arg("image0"), py::arg("image1"), py::arg("K0") = py::none(),
           py::arg("K1") = py::none(),
           "SIFT, nearest neighbours, the network, E/F and the pose of two images: paths, or "
           "H×W×3 uint8 BGR (as cv2.imread) or H×W uint8 arrays. K0, K1: (fx, fy, cx, cy) or "
           "3×3; an image without one takes its EXIF focal, else the prior f = 1.2·max(w, h) (a "
           "fundamental-mode model: F alone), as oanet match does. -> MatchResult")
      .def("filter", &filter, py::arg("correspondences"), py::arg("K0") = py::none(),
           py::arg("K1") = py::none(), py::arg("side") = py::none(),
           "The network on your own matches: correspondences N×4 float (x0, y0, x1, y1 in "
           "pixels), side N×s (the model's side_channels) or None. Every row is scored. "
           "-> FilterResult")
      .def("filter_batch", &filter_batch, py::arg("correspondences"), py::arg("K0") = py::none(),
           py::arg("K1") = py::none(), py::arg("side") = py::none(),
           "filter on several pairs: lists of one entry per pair (K0, K1, side: a list or None). "
           "Pairs with the same N run as one batch, one device submission. -> [FilterResult]")
      .def("_cpp_filter_seconds", &cpp_filter_seconds, py::arg("correspondences"),
           py::arg("K0") = py::none(), py::arg("K1") = py::none(), py::arg("side") = py::none(),
           py::arg("repeats") = 1,
           "Seconds per call of the C++ Matcher::filter on this input, converted once (for "
           "measuring the numpy path's overhead).");
}
