#include "numpy_inputs.h"

#include <cmath>
#include <cstdint>
#include <sstream>

namespace oanet::python {
namespace {

// str(|object|), as Python prints it.
std::string text(const py::handle& object) { return py::str(object).cast<std::string>(); }

std::string shape_of(const py::array& a) {
  std::ostringstream out;
  out << "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) out << (d ? ", " : "") << a.shape(d);
  out << (a.ndim() == 1 ? ",)" : ")");
  return out.str();
}

py::array numpy_array(const py::handle& object, const std::string& name, const char* what) {
  if (!py::isinstance<py::array>(object))
    throw py::value_error(name + " must be a numpy array (" + what + "), got " +
                          text(py::type::of(object).attr("__name__")));
  return py::reinterpret_borrow<py::array>(object);
}

void check_contiguous(const py::array& a, const std::string& name) {
  if (!(a.flags() & py::array::c_style))
    throw py::value_error(name +
                          " must be C-contiguous (a slice or a transpose is not): pass "
                          "numpy.ascontiguousarray(" +
                          name + ")");
}

template <class T>
void copy_finite(const py::array& a, const std::string& name, py::ssize_t columns,
                 std::vector<float>& out) {
  const T* data = static_cast<const T*>(a.data());
  const auto n = static_cast<std::size_t>(a.size());
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(data[i])) {
      std::ostringstream message;
      message << name << "[" << i / static_cast<std::size_t>(columns);
      if (a.ndim() == 2) message << ", " << i % static_cast<std::size_t>(columns);
      message << "] is " << data[i] << ": every value must be finite";
      throw py::value_error(message.str());
    }
    out[i] = static_cast<float>(data[i]);
  }
}

}  // namespace

std::vector<float> float_rows(const py::handle& array, const std::string& name,
                              py::ssize_t columns) {
  const std::string wanted = columns == 1 ? "N or N×1" : "N×" + std::to_string(columns);
  const py::array a = numpy_array(array, name, (wanted + ", float32").c_str());
  // array_t's check compares dtypes as numpy does, byte order included.
  const bool single = py::isinstance<py::array_t<float>>(a);
  if (!single && !py::isinstance<py::array_t<double>>(a))
    throw py::value_error(name + " must be float32 or float64 (native byte order), got " +
                          text(a.dtype()));
  const bool shape_ok = (a.ndim() == 2 && a.shape(1) == columns) || (a.ndim() == 1 && columns == 1);
  if (!shape_ok) throw py::value_error(name + " must be " + wanted + ", got shape " + shape_of(a));
  if (a.shape(0) == 0) throw py::value_error(name + " is empty (shape " + shape_of(a) + ")");
  check_contiguous(a, name);
  std::vector<float> out;
  if (single)
    copy_finite<float>(a, name, columns, out);
  else
    copy_finite<double>(a, name, columns, out);
  return out;
}

std::optional<CameraIntrinsics> intrinsics(const py::handle& K, const std::string& name) {
  if (K.is_none()) return std::nullopt;
  const char* form =
      "4 numbers fx, fy, cx, cy or a 3×3 matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]";
  // ensure converts as numpy.asarray(K, float64) would, and is empty where that fails.
  const auto k = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(K);
  if (!k) throw py::value_error(name + " must be " + form);
  const double* v = k.data();
  for (py::ssize_t i = 0; i < k.size(); ++i)
    if (!std::isfinite(v[i])) throw py::value_error(name + " has a value that is not finite");
  if (k.ndim() == 1 && k.shape(0) == 4) return CameraIntrinsics{v[0], v[1], v[2], v[3]};
  if (k.ndim() == 2 && k.shape(0) == 3 && k.shape(1) == 3) {
    if (v[1] != 0 || v[3] != 0 || v[6] != 0 || v[7] != 0 || v[8] != 1)
      throw py::value_error(name +
                            " must be [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (no skew, "
                            "last row 0 0 1)");
    return CameraIntrinsics{v[0], v[4], v[2], v[5]};
  }
  throw py::value_error(name + " must be " + form + ", got shape " + shape_of(k));
}

std::optional<std::string> path_of(const py::handle& object) {
  if (py::isinstance<py::str>(object)) return object.cast<std::string>();
  if (py::hasattr(object, "__fspath__")) {
    const py::object path = py::module_::import("os").attr("fspath")(object);
    if (py::isinstance<py::str>(path)) return path.cast<std::string>();
  }
  return std::nullopt;
}

ImageView image_view(const py::handle& array, const std::string& name) {
  const py::array a = numpy_array(array, name, "H×W×3 uint8 BGR or H×W uint8, or a path");
  if (a.dtype().kind() != 'u' || a.dtype().itemsize() != 1)
    throw py::value_error(name + " must be uint8, got " + text(a.dtype()));
  if (!(a.ndim() == 2 || (a.ndim() == 3 && a.shape(2) == 3)))
    throw py::value_error(name + " must be H×W×3 (BGR) or H×W (grey), got shape " + shape_of(a));
  if (a.size() == 0) throw py::value_error(name + " is empty (shape " + shape_of(a) + ")");
  check_contiguous(a, name);
  if (a.shape(0) > INT32_MAX || a.shape(1) > INT32_MAX)
    throw py::value_error(name + " is too large (shape " + shape_of(a) + ")");
  return ImageView{static_cast<const std::uint8_t*>(a.data()), static_cast<int>(a.shape(1)),
                   static_cast<int>(a.shape(0)), a.ndim() == 3 ? 3 : 1};
}

FilterInput filter_input(const py::handle& correspondences, const py::handle& K0,
                         const py::handle& K1, const py::handle& side,
                         const std::vector<std::string>& side_channels, const std::string& suffix) {
  FilterInput in;
  in.xy = float_rows(correspondences, "correspondences" + suffix, 4);
  const std::size_t n = in.xy.size() / 4;
  const auto columns = static_cast<py::ssize_t>(side_channels.size());
  std::string names;
  for (const std::string& s : side_channels) names += (names.empty() ? "" : ", ") + s;
  if (columns == 0 && !side.is_none())
    throw py::value_error("side" + suffix + ": the model takes no side channels; pass None");
  if (columns > 0) {
    const std::string wanted = "N×" + std::to_string(columns) + " (" + names + ")";
    if (side.is_none())
      throw py::value_error("side" + suffix + ": the model takes " + names +
                            " per correspondence: give an " + wanted + " array");
    in.side = float_rows(side, "side" + suffix, columns);
    if (in.side.size() != n * static_cast<std::size_t>(columns))
      throw py::value_error("side" + suffix + " has " +
                            std::to_string(in.side.size() / static_cast<std::size_t>(columns)) +
                            " rows for " + std::to_string(n) + " correspondences");
  }
  in.K0 = intrinsics(K0, "K0" + suffix);
  in.K1 = intrinsics(K1, "K1" + suffix);
  if (in.K0.has_value() != in.K1.has_value())
    throw py::value_error("K0" + suffix + ", K1" + suffix +
                          ": give the intrinsics of both images or of neither (fundamental mode)");
  return in;
}

}  // namespace oanet::python
