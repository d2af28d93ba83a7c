// The Python arguments of oanet_vk, checked and converted to the C++ API's types. Every check
// throws pybind11::value_error (Python's ValueError) naming the argument and what to give.
#pragma once
#include <oanet/matcher.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <optional>
#include <string>
#include <vector>

namespace oanet::python {

namespace py = pybind11;

// A C-contiguous float32 or float64 array of |columns| columns (2-D N × columns; 1-D N when
// |columns| is 1), not empty, every value finite: its values row-major as float32 (the network's
// type).
std::vector<float> float_rows(const py::handle& array, const std::string& name,
                              py::ssize_t columns);

// None; 4 numbers (fx, fy, cx, cy); or a 3×3 matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]].
std::optional<CameraIntrinsics> intrinsics(const py::handle& K, const std::string& name);

// A str or os.PathLike: its path; anything else: nullopt.
std::optional<std::string> path_of(const py::handle& object);

// An H×W×3 (BGR, as cv2.imread) or H×W (grey) C-contiguous uint8 array, not empty, borrowed:
// the caller keeps |array| alive while the view is used.
ImageView image_view(const py::handle& array, const std::string& name);

// filter's input: |correspondences| N×4 pixels, |side| the model's side channels (None when it
// takes none), |K0|, |K1|.
FilterInput filter_input(const py::handle& correspondences, const py::handle& K0,
                         const py::handle& K1, const py::handle& side,
                         const std::vector<std::string>& side_channels,
                         const std::string& suffix = "");

}  // namespace oanet::python
