#include "host/match/intrinsics_sources.h"

#include <algorithm>

namespace oanet {

const char* k_source_name(KSource source) {
  switch (source) {
    case KSource::kGiven:
      return "given";
    case KSource::kExif:
      return "exif";
    case KSource::kPrior:
      return "prior";
    case KSource::kNone:
      break;
  }
  return "none";
}

Intrinsics prior_intrinsics(const cv::Size& size) {
  const double f = kPriorFocalFactor * std::max(size.width, size.height);
  return make_intrinsics(f, f, (size.width - 1) / 2.0, (size.height - 1) / 2.0, "the prior");
}

ImageIntrinsics image_intrinsics(const std::optional<Intrinsics>& given, const std::string& path,
                                 const cv::Size& size) {
  ImageIntrinsics k;
  if (given) {
    k.K = given;
    k.source = KSource::kGiven;
    return k;
  }
  ExifIntrinsics exif = intrinsics_from_exif(path, size);
  k.warning = std::move(exif.warning);
  if (exif.K) {
    k.K = exif.K;
    k.source = KSource::kExif;
    k.detail = std::move(exif.detail);
  }
  return k;
}

bool knows_both(const ImageIntrinsics& k0, const ImageIntrinsics& k1) { return k0.K && k1.K; }

std::optional<CameraPair> complete_cameras(ImageIntrinsics& k0, const cv::Size& size0,
                                           ImageIntrinsics& k1, const cv::Size& size1,
                                           bool fundamental) {
  if (!knows_both(k0, k1)) {
    if (fundamental) {  // F alone: a K of one image only would not be used
      for (ImageIntrinsics* k : {&k0, &k1}) k->K.reset(), k->source = KSource::kNone;
      return std::nullopt;
    }
    for (auto [k, size] : {std::pair(&k0, size0), std::pair(&k1, size1)}) {
      if (k->K) continue;
      k->K = prior_intrinsics(size);
      k->source = KSource::kPrior;
      k->detail = "f = 1.2 max(w, h), principal point at the centre";
    }
  }
  return CameraPair{*k0.K, *k1.K};
}

void check_cameras_for_images(const CameraPair& cameras, const cv::Size& size0,
                              const cv::Size& size1, const std::string& name0,
                              const std::string& name1) {
  check_intrinsics_for_image(cameras.K0, size0.width, size0.height, "K0", name0);
  check_intrinsics_for_image(cameras.K1, size1.width, size1.height, "K1", name1);
}

}  // namespace oanet
