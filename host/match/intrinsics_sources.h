// Where each image's K comes from when `oanet match` runs a pair, in this order:
//   1. given: --K0/--K1, --intrinsics or the pairs-file line;
//   2. the photo's EXIF (host/match/exif_intrinsics.h);
//   3. none: a fundamental-mode model runs the pair without K (host/match/default_model.h picks
//      one shipped next to the default model when an image has no K);
//   4. the prior COLMAP uses for an uncalibrated camera: f = 1.2 · max(w, h), the principal point
//      at the image centre ((w − 1)/2, (h − 1)/2: pixel centres at integers).
#pragma once
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "host/match/exif_intrinsics.h"
#include "host/match/intrinsics.h"

namespace oanet {

enum class KSource { kGiven, kExif, kNone, kPrior };

// "given", "exif", "none", "prior": the names --json writes.
const char* k_source_name(KSource source);

inline constexpr double kPriorFocalFactor = 1.2;  // f = 1.2 · max(w, h)

Intrinsics prior_intrinsics(const cv::Size& size);

// One image's K before the pair is completed: given, from EXIF, or not yet known (kNone).
struct ImageIntrinsics {
  std::optional<Intrinsics> K;
  KSource source = KSource::kNone;
  std::string detail;   // how K was found (EXIF tags, the prior's formula)
  std::string warning;  // the EXIF was there but unusable (why)
};

// kGiven with |given|, else the EXIF of |path| (decoded size |size|), else kNone with the EXIF's
// warning.
ImageIntrinsics image_intrinsics(const std::optional<Intrinsics>& given, const std::string& path,
                                 const cv::Size& size);

// Both images' K known: whether the pair is calibrated without the prior (the model choice of
// host/match/default_model.h depends on it).
bool knows_both(const ImageIntrinsics& k0, const ImageIntrinsics& k1);

// Completes a pair: both K known: calibrated. Otherwise, with a |fundamental| model, uncalibrated
// (nullopt: F alone; the sources stay kNone); with an essential one, the prior for each image
// without K (its source becomes kPrior).
std::optional<CameraPair> complete_cameras(ImageIntrinsics& k0, const cv::Size& size0,
                                           ImageIntrinsics& k1, const cv::Size& size1,
                                           bool fundamental);

// check_intrinsics_for_image on both cameras of a pair, whatever gave them (given, EXIF, the
// prior): the images |name0| and |name1| as decoded, |size0| and |size1|.
void check_cameras_for_images(const CameraPair& cameras, const cv::Size& size0,
                              const cv::Size& size1, const std::string& name0,
                              const std::string& name1);

}  // namespace oanet
