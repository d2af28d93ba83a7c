#include "host/match/exif_intrinsics.h"

#include <libexif/exif-data.h>
#include <libexif/exif-loader.h>
#include <libexif/exif-log.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <memory>
#include <sstream>
#include <vector>

#include "base/error.h"

namespace oanet {
namespace {

struct LoaderDeleter {
  void operator()(ExifLoader* l) const { exif_loader_unref(l); }
};
struct DataDeleter {
  void operator()(ExifData* d) const { exif_data_unref(d); }
};
struct LogDeleter {
  void operator()(ExifLog* l) const { exif_log_unref(l); }
};

// The first corrupt-data message libexif logs while parsing. Maker notes (vendor blobs that
// libexif also interprets) are left out: their errors say nothing about the standard tags.
void capture_corruption(ExifLog*, ExifLogCode code, const char* domain, const char* format,
                        va_list args, void* data) {
  if (code != EXIF_LOG_CODE_CORRUPT_DATA && code != EXIF_LOG_CODE_NO_MEMORY) return;
  const std::string where = domain ? domain : "libexif";
  if (where.rfind("ExifMnote", 0) == 0) return;
  auto* first = static_cast<std::string*>(data);
  if (!first->empty()) return;
  char text[256];
  std::vsnprintf(text, sizeof text, format, args);
  *first = where + ": " + text;
}

// A SHORT, LONG or RATIONAL tag's first value; absent when the tag is not there. A rational with
// a zero denominator is NaN (0/0) or infinite, which the callers reject.
std::optional<double> number(ExifData* data, ExifIfd ifd, ExifTag tag) {
  ExifEntry* e = exif_content_get_entry(data->ifd[ifd], tag);
  if (!e || !e->data || e->components < 1) return std::nullopt;
  const ExifByteOrder order = exif_data_get_byte_order(data);
  switch (e->format) {
    case EXIF_FORMAT_SHORT:
      if (e->size < 2) return std::nullopt;
      return exif_get_short(e->data, order);
    case EXIF_FORMAT_LONG:
      if (e->size < 4) return std::nullopt;
      return exif_get_long(e->data, order);
    case EXIF_FORMAT_RATIONAL: {
      if (e->size < 8) return std::nullopt;
      const ExifRational r = exif_get_rational(e->data, order);
      return static_cast<double>(r.numerator) / static_cast<double>(r.denominator);
    }
    default:
      return std::nullopt;
  }
}

std::string text_of(double v) {
  if (std::isnan(v)) return "nan";  // a 0/0 rational; the sign of a NaN says nothing
  std::ostringstream s;
  s << v;
  return s.str();
}

// The 35 mm-equivalent focal of |f| pixels on an image whose longer side is |longer| pixels.
double focal35(double f, int longer) { return f / longer * 36; }

bool plausible(double f, int longer) {
  return std::isfinite(f) && f > 0 && focal35(f, longer) >= kMinFocal35 &&
         focal35(f, longer) <= kMaxFocal35;
}

// Millimetres per FocalPlaneResolutionUnit (2: inch, 3: cm; 4: mm and 5: µm are written by
// some cameras although the standard stops at 3). 0: an unknown unit.
double unit_mm(double unit) {
  if (unit == 2) return 25.4;
  if (unit == 3) return 10;
  if (unit == 4) return 1;
  if (unit == 5) return 1e-3;
  return 0;
}

struct Focal {
  double fx = 0, fy = 0;
  std::string detail;
};

// FocalLength × sensor resolution, in stored pixels; absent (with |problems| where the tags are
// bad) when the sensor size is not known.
std::optional<Focal> sensor_focal(ExifData* data, int stored_w, int stored_h,
                                  std::vector<std::string>& problems) {
  const std::optional<double> focal = number(data, EXIF_IFD_EXIF, EXIF_TAG_FOCAL_LENGTH);
  if (!focal) return std::nullopt;
  if (!std::isfinite(*focal) || *focal <= 0) {
    problems.push_back("FocalLength is " + text_of(*focal));
    return std::nullopt;
  }
  const std::optional<double> xres = number(data, EXIF_IFD_EXIF, EXIF_TAG_FOCAL_PLANE_X_RESOLUTION);
  if (!xres) return std::nullopt;  // no sensor size: the focal in mm alone says nothing
  std::optional<double> yres = number(data, EXIF_IFD_EXIF, EXIF_TAG_FOCAL_PLANE_Y_RESOLUTION);
  if (!yres) yres = xres;
  const double unit =
      unit_mm(number(data, EXIF_IFD_EXIF, EXIF_TAG_FOCAL_PLANE_RESOLUTION_UNIT).value_or(2));
  if (!std::isfinite(*xres) || *xres <= 0 || !std::isfinite(*yres) || *yres <= 0 || unit == 0) {
    problems.push_back("the sensor size (FocalPlaneX/YResolution " + text_of(*xres) + "/" +
                       text_of(*yres) + ", ResolutionUnit) is not usable");
    return std::nullopt;
  }
  // The resolutions are of the image the camera wrote; a resized copy keeps PixelX/YDimension.
  const std::optional<double> px = number(data, EXIF_IFD_EXIF, EXIF_TAG_PIXEL_X_DIMENSION);
  const std::optional<double> py = number(data, EXIF_IFD_EXIF, EXIF_TAG_PIXEL_Y_DIMENSION);
  const double sx = px && *px > 0 ? stored_w / *px : 1;
  const double sy = py && *py > 0 ? stored_h / *py : sx;
  Focal f;
  f.fx = *focal * *xres / unit * sx;
  f.fy = *focal * *yres / unit * sy;
  f.detail = "FocalLength " + text_of(*focal) + " mm with the sensor resolution " + text_of(*xres) +
             " px per " + text_of(unit) + " mm";
  return f;
}

}  // namespace

ExifIntrinsics intrinsics_from_exif(const std::string& path, const cv::Size& decoded) {
  OANET_CHECK(decoded.width > 0 && decoded.height > 0, path, ": an empty image has no intrinsics");
  ExifIntrinsics out;
  std::unique_ptr<ExifLoader, LoaderDeleter> loader(exif_loader_new());
  std::unique_ptr<ExifLog, LogDeleter> log(exif_log_new());
  OANET_CHECK(loader && log, path, ": libexif could not allocate its loader");
  std::string corruption;
  exif_log_set_func(log.get(), capture_corruption, &corruption);
  exif_loader_log(loader.get(), log.get());
  exif_loader_write_file(loader.get(), path.c_str());
  const unsigned char* bytes = nullptr;
  unsigned int size = 0;
  exif_loader_get_buf(loader.get(), &bytes, &size);
  if (!bytes || size == 0) return out;  // no EXIF at all
  std::unique_ptr<ExifData, DataDeleter> data(exif_data_new());
  OANET_CHECK(data != nullptr, path, ": libexif could not allocate its data");
  // Read as written: the specification option would add and "fix" tags.
  exif_data_unset_option(data.get(), EXIF_DATA_OPTION_FOLLOW_SPECIFICATION);
  exif_data_log(data.get(), log.get());
  exif_data_load_data(data.get(), bytes, size);
  if (!corruption.empty()) {
    out.warning = "its EXIF is corrupt (" + corruption + ")";
    return out;
  }

  const double orientation = number(data.get(), EXIF_IFD_0, EXIF_TAG_ORIENTATION).value_or(1);
  if (orientation >= 1 && orientation <= 8) out.orientation = static_cast<int>(orientation);
  const bool transposed = out.orientation >= 5;  // 5–8 swap the stored axes
  const int w = decoded.width, h = decoded.height, longer = std::max(w, h);
  const int stored_w = transposed ? h : w, stored_h = transposed ? w : h;
  std::vector<std::string> problems;
  std::optional<Focal> focal;
  if (const auto f35 = number(data.get(), EXIF_IFD_EXIF, EXIF_TAG_FOCAL_LENGTH_IN_35MM_FILM)) {
    // 0 means "unknown" in the standard: then the sensor path may still know.
    if (*f35 != 0) {
      const double f = *f35 / 36 * longer;
      if (plausible(f, longer))
        focal = Focal{f, f, "FocalLengthIn35mmFilm " + text_of(*f35) + " mm"};
      else
        problems.push_back("FocalLengthIn35mmFilm " + text_of(*f35) + " mm is outside [" +
                           text_of(kMinFocal35) + ", " + text_of(kMaxFocal35) + "] mm");
    } else {
      problems.push_back("FocalLengthIn35mmFilm is 0 (unknown)");
    }
  }
  if (!focal) {
    if (auto s = sensor_focal(data.get(), stored_w, stored_h, problems)) {
      if (transposed) std::swap(s->fx, s->fy);
      if (plausible(s->fx, longer) && plausible(s->fy, longer))
        focal = std::move(s);
      else
        problems.push_back(s->detail + " gives a focal of " + text_of(s->fx) + " x " +
                           text_of(s->fy) + " px, a 35 mm-equivalent outside [" +
                           text_of(kMinFocal35) + ", " + text_of(kMaxFocal35) + "] mm");
    }
  }
  if (!focal) {
    for (std::size_t i = 0; i < problems.size(); ++i)
      out.warning += (i ? "; " : "EXIF ") + problems[i];
    return out;
  }
  out.K = make_intrinsics(focal->fx, focal->fy, (w - 1) / 2.0, (h - 1) / 2.0, path);
  out.detail = focal->detail;
  if (out.orientation != 1) out.detail += ", orientation " + std::to_string(out.orientation);
  return out;
}

}  // namespace oanet
