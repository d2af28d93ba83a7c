// oanet::Matcher on the match pipeline of `oanet match` (host/match, tools/cli/match_model.h):
// the public types are converted at the boundary, and every internal error becomes MatcherError.
#include "oanet/matcher.h"

#include <exception>
#include <utility>

#include "base/error.h"
#include "host/data/sift_matching.h"
#include "host/match/match_pipeline.h"
#include "runtime/errors.h"
#include "tools/cli/exit_codes.h"
#include "tools/cli/match_model.h"

namespace oanet {
namespace {

// Runs |f|, turning the library's errors (bad input, bad option, no device) into MatcherError.
template <class F>
auto translate_errors(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const MatcherError&) {
    throw;
  } catch (const rt::DeviceUnavailable& e) {  // an oanet::Error: first
    throw MatcherError(std::string("no usable Vulkan device: ") + e.what());
  } catch (const Error& e) {
    throw MatcherError(e.what());
  } catch (const cli::UsageError& e) {
    throw MatcherError(e.what());
  }
}

std::optional<CameraPair> cameras_of(const std::optional<CameraIntrinsics>& K0,
                                     const std::optional<CameraIntrinsics>& K1) {
  OANET_CHECK(K0.has_value() == K1.has_value(),
              "Matcher: give the intrinsics of both images or of neither (fundamental mode)");
  if (!K0) return std::nullopt;
  return CameraPair{make_intrinsics(K0->fx, K0->fy, K0->cx, K0->cy, "K0"),
                    make_intrinsics(K1->fx, K1->fy, K1->cx, K1->cy, "K1")};
}

std::vector<cv::Point2f> cv_points(const std::vector<Point2>& points) {
  std::vector<cv::Point2f> out;
  out.reserve(points.size());
  for (const Point2& p : points) out.emplace_back(p.x, p.y);
  return out;
}

std::vector<Point2> public_points(const std::vector<cv::Point2f>& points) {
  std::vector<Point2> out;
  out.reserve(points.size());
  for (const cv::Point2f& p : points) out.push_back({p.x, p.y});
  return out;
}

ImageFeatures image_features(const Features& f, const char* name) {
  const std::size_t expected = f.keypoints.size() * static_cast<std::size_t>(f.descriptor_size);
  OANET_CHECK(f.descriptor_size > 0 && f.descriptors.size() == expected, name, ": ",
              f.descriptors.size(), " descriptor values for ", f.keypoints.size(),
              " keypoints of ", f.descriptor_size);
  ImageFeatures out;
  out.points = cv_points(f.keypoints);
  out.descriptors = cv::Mat(static_cast<int>(f.keypoints.size()), f.descriptor_size, CV_32F,
                            const_cast<float*>(f.descriptors.data()))
                        .clone();
  return out;
}

MatchOutput public_output(const MatchResult& r) {
  MatchOutput out;
  out.keypoints0 = public_points(r.putative.keypoints0);
  out.keypoints1 = public_points(r.putative.keypoints1);
  for (std::size_t k = 0; k < r.used.size(); ++k) {
    const auto m = static_cast<std::size_t>(r.used[k]);
    Match match;
    match.index0 = r.putative.index0[m];
    match.index1 = r.putative.index1[m];
    match.logit = static_cast<float>(r.logits[k]);
    match.weight = static_cast<float>(r.weights[k]);
    match.inlier = r.inlier[k];
    match.ransac_inlier = !r.ransac_inlier.empty() && r.ransac_inlier[k];
    out.matches.push_back(match);
  }
  out.inliers = static_cast<std::size_t>(r.inliers());
  out.calibrated = r.calibrated;
  out.E = r.E;
  out.F = r.F;
  out.pose_ok = r.pose.ok;
  out.R = r.pose.R;
  out.t = r.pose.t;
  return out;
}

}  // namespace

struct Matcher::Impl {
  cli::MatchModel model;
  MatchSettings settings;
};

Matcher::Matcher(const MatcherOptions& o) {
  impl_ = translate_errors([&] {
    auto impl = std::make_unique<Impl>();
    cli::DeviceChoice device;
    device.name = o.device;
    device.precision = o.precision;
    OANET_CHECK(o.device == "auto" || o.device == "vulkan" || o.device == "cpu",
                "MatcherOptions::device must be auto, vulkan or cpu, got '", o.device, "'");
    OANET_CHECK(o.features >= 8, "MatcherOptions::features must be at least 8, got ", o.features);
    OANET_CHECK(o.ransac_iterations >= 1, "MatcherOptions::ransac_iterations must be at least 1");
    impl->model = cli::open_match_model(
        o.checkpoint.empty() ? std::nullopt : std::optional(o.checkpoint), device, o.use_ratio,
        o.use_mutual);
    impl->settings.sift.features = o.features;
    impl->settings.sift.max_size = o.max_size;
    impl->settings.filters = impl->model.filters;
    impl->settings.ransac = o.ransac;
    impl->settings.ransac_options = {o.ransac_threshold, o.ransac_probability,
                                     o.ransac_iterations};
    return impl;
  });
}

Matcher::~Matcher() = default;
Matcher::Matcher(Matcher&&) noexcept = default;
Matcher& Matcher::operator=(Matcher&&) noexcept = default;

const std::string& Matcher::device() const { return impl_->model.device; }

MatchOutput Matcher::match_images(const std::string& image0, const std::string& image1,
                                  const std::optional<CameraIntrinsics>& K0,
                                  const std::optional<CameraIntrinsics>& K1) {
  return translate_errors([&] {
    const std::optional<CameraPair> cameras = cameras_of(K0, K1);
    return public_output(oanet::match_images(*impl_->model.backend, load_image(image0),
                                             load_image(image1), cameras, impl_->settings,
                                             image0, image1));
  });
}

MatchOutput Matcher::match_features(const Features& features0, const Features& features1,
                                    const std::optional<CameraIntrinsics>& K0,
                                    const std::optional<CameraIntrinsics>& K1) {
  return translate_errors([&] {
    const std::optional<CameraPair> cameras = cameras_of(K0, K1);
    const ImageFeatures f0 = image_features(features0, "features0");
    const ImageFeatures f1 = image_features(features1, "features1");
    OANET_CHECK(f1.points.size() >= 2, "features1: ", f1.points.size(),
                " keypoints, at least 2 are needed to match");
    return public_output(match_putative(*impl_->model.backend, nearest_neighbour_matches(f0, f1),
                                        cameras, impl_->settings, "match_features"));
  });
}

MatchOutput Matcher::match_correspondences(const Correspondences& c,
                                           const std::optional<CameraIntrinsics>& K0,
                                           const std::optional<CameraIntrinsics>& K1) {
  return translate_errors([&] {
    const std::optional<CameraPair> cameras = cameras_of(K0, K1);
    OANET_CHECK(c.points0.size() == c.points1.size(), "match_correspondences: ",
                c.points0.size(), " points0 but ", c.points1.size(), " points1");
    PutativeMatches m;
    m.keypoints0 = cv_points(c.points0);
    m.keypoints1 = cv_points(c.points1);
    m.index0.resize(c.points0.size());
    for (std::size_t i = 0; i < m.index0.size(); ++i) m.index0[i] = static_cast<int>(i);
    m.index1 = m.index0;
    m.ratio = c.ratio;
    m.mutual = c.mutual;
    return public_output(match_putative(*impl_->model.backend, m, cameras, impl_->settings,
                                        "match_correspondences"));
  });
}

}  // namespace oanet
