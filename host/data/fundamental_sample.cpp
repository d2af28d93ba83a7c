#include "host/data/fundamental_sample.h"

#include <cmath>
#include <vector>

#include "base/error.h"
#include "host/geometry/fundamental.h"

namespace oanet {
namespace {

bool valid_focal(float f) { return std::isfinite(f) && f > 0.0f; }

void check_focal(const std::array<float, 2>& f, const char* field, const std::string& where) {
  for (int k = 0; k < 2; ++k)
    OANET_CHECK(valid_focal(f[k]), where, ", field '", field,
                "': ", k == 0 ? "fx" : "fy", " is ", f[k],
                "; fundamental mode needs the focal lengths (a positive number of pixels) to "
                "rebuild pixel coordinates: use a dump with intrinsics, or drop --use_fundamental");
}

void check_centre(float c, const char* field, const std::string& where) {
  OANET_CHECK(std::isfinite(c), where, ", field '", field, "': ", c,
              " is not a principal point; fundamental mode needs it to rebuild pixel coordinates");
}

// Columns |first|, |first|+1 of the n×4 rows, mapped by |frame| into an n×2 list.
std::vector<double> mapped_columns(const std::vector<float>& xs, int first,
                                   const Matrix3x3& frame) {
  std::vector<double> out;
  out.reserve(xs.size() / 2);
  for (std::size_t i = 0; i < xs.size(); i += 4) {
    const auto p = map_point(frame, xs[i + first], xs[i + first + 1]);
    out.insert(out.end(), p.begin(), p.end());
  }
  return out;
}

Matrix3x3 hartley_of(const std::vector<double>& pixels, const char* image,
                     const std::string& where) {
  try {
    return hartley_normalization(pixels.data(), static_cast<std::int64_t>(pixels.size() / 2));
  } catch (const Error& e) {
    throw Error(detail::concat(where, ", field 'xs' (", image, "): ", e.what()));
  }
}

}  // namespace

bool has_intrinsics(const PairRecord& r) {
  return valid_focal(r.f1[0]) && valid_focal(r.f1[1]) && valid_focal(r.f2[0]) &&
         valid_focal(r.f2[1]) && std::isfinite(r.cx1) && std::isfinite(r.cy1) &&
         std::isfinite(r.cx2) && std::isfinite(r.cy2);
}

PairFrames pair_intrinsics(const PairRecord& r, const std::string& where) {
  check_focal(r.f1, "f1s", where);
  check_focal(r.f2, "f2s", where);
  check_centre(r.cx1, "cx1s", where);
  check_centre(r.cy1, "cy1s", where);
  check_centre(r.cx2, "cx2s", where);
  check_centre(r.cy2, "cy2s", where);
  PairFrames frames;
  frames.K1 = intrinsics_matrix(r.f1[0], r.f1[1], r.cx1, r.cy1);
  frames.K2 = intrinsics_matrix(r.f2[0], r.f2[1], r.cx2, r.cy2);
  return frames;
}

void to_hartley_frames(std::vector<float>& xs, PairFrames& frames, const std::string& where) {
  const std::vector<double> pixels1 = mapped_columns(xs, 0, frames.K1);  // n×2
  const std::vector<double> pixels2 = mapped_columns(xs, 2, frames.K2);  // n×2
  frames.T1 = hartley_of(pixels1, "image 1", where);
  frames.T2 = hartley_of(pixels2, "image 2", where);
  for (std::size_t i = 0; i < xs.size() / 4; ++i) {
    const auto a = map_point(frames.T1, pixels1[2 * i], pixels1[2 * i + 1]);
    const auto b = map_point(frames.T2, pixels2[2 * i], pixels2[2 * i + 1]);
    xs[4 * i] = static_cast<float>(a[0]);
    xs[4 * i + 1] = static_cast<float>(a[1]);
    xs[4 * i + 2] = static_cast<float>(b[0]);
    xs[4 * i + 3] = static_cast<float>(b[1]);
  }
}

}  // namespace oanet
