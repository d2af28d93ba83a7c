// The intrinsics a photo's EXIF implies (read with libexif), for the pixels as cv::imread decodes
// them, which applies the EXIF orientation. The focal, in this order:
//   FocalLengthIn35mmFilm f35:  f = f35 / 36 · max(w, h)  (36 mm: the 35 mm frame's long side);
//   FocalLength with the sensor's FocalPlaneX/YResolution (and ResolutionUnit): fx = focal ·
//     resolution / unit, scaled by the stored width over PixelXDimension where that is given
//     (a photo resized after the camera wrote its EXIF); fx and fy swap where the orientation
//     transposes the image (5–8).
// The principal point is the centre of the decoded image, ((w − 1)/2, (h − 1)/2) (pixel centres
// at integers). A focal that is 0, not finite or implausible (35 mm-equivalent outside
// [kMinFocal35, kMaxFocal35] mm), or EXIF that libexif reports as corrupt, gives no K and a
// warning saying why: the caller falls back (host/match/intrinsics_sources.h).
#pragma once
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "host/match/intrinsics.h"

namespace oanet {

inline constexpr double kMinFocal35 = 3.6;   // mm, a 140° horizontal field of view
inline constexpr double kMaxFocal35 = 3600;  // mm, about 0.6°

struct ExifIntrinsics {
  std::optional<Intrinsics> K;  // absent: the EXIF gives no usable focal
  std::string detail;           // with K: which tags gave it, e.g. "FocalLengthIn35mmFilm 28 mm"
  std::string warning;          // EXIF there but unusable (why); empty when simply absent
  int orientation = 1;          // EXIF orientation, 1–8 (1 when absent or invalid)
};

// |decoded|: the image's size as cv::imread returns it. A file without EXIF (a PNG, a JPEG
// without APP1) gives no K and no warning. Never throws for bad EXIF; throws oanet::Error only
// when |path| cannot be read.
ExifIntrinsics intrinsics_from_exif(const std::string& path, const cv::Size& decoded);

}  // namespace oanet
