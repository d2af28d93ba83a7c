// oanet::Matcher on the match pipeline of `oanet match` (host/match, backends/model_loading.h):
// the public types are converted at the boundary, and every internal error becomes MatcherError,
// an option's named as its MatcherOptions field.
#include "oanet/matcher.h"

#include <cmath>
#include <exception>
#include <utility>

#include "backends/model_loading.h"
#include "base/error.h"
#include "base/option_error.h"
#include "host/data/dump_file.h"
#include "host/data/sift_matching.h"
#include "host/match/default_model.h"
#include "host/match/intrinsics_sources.h"
#include "host/match/match_filters.h"
#include "host/match/match_pipeline.h"
#include "runtime/errors.h"

namespace oanet {
namespace {

// Runs |f|, turning the library's errors (bad input, bad option, no device) into MatcherError.
template <class F>
auto translate_errors(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const MatcherError&) {
    throw;
  } catch (const OptionError& e) {  // an oanet::Error: first
    throw MatcherError("MatcherOptions::" + e.field() + ": " + e.what());
  } catch (const rt::DeviceUnavailable& e) {  // an oanet::Error: first
    throw MatcherDeviceError(std::string("no usable Vulkan device: ") + e.what());
  } catch (const rt::VulkanError& e) {
    throw MatcherDeviceError(e.what());
  } catch (const Error& e) {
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

std::optional<Intrinsics> intrinsics_of(const std::optional<CameraIntrinsics>& K,
                                        const char* name) {
  if (!K) return std::nullopt;
  return make_intrinsics(K->fx, K->fy, K->cx, K->cy, name);
}

// One image's K before the pair is completed: given, else from |path|'s EXIF (none for an image
// in memory, |path| empty), else not yet known.
ImageIntrinsics known_intrinsics(const std::optional<CameraIntrinsics>& K, const char* name,
                                 const std::string& path, const cv::Size& size) {
  const std::optional<Intrinsics> given = intrinsics_of(K, name);
  if (!path.empty()) return image_intrinsics(given, path, size);
  ImageIntrinsics k;
  if (given) k.K = given, k.source = KSource::kGiven;
  return k;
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
              f.descriptors.size(), " descriptor values for ", f.keypoints.size(), " keypoints of ",
              f.descriptor_size);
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
  // Given K or none; match_images says where its K came from instead.
  out.k_source0 = out.k_source1 = k_source_name(r.calibrated ? KSource::kGiven : KSource::kNone);
  out.E = r.E;
  out.F = r.F;
  out.pose_ok = r.pose.ok;
  out.pose_failure = r.pose_failure;
  out.R = r.pose.R;
  out.t = r.pose.t;
  out.timings = {r.timings.features, r.timings.matching, r.timings.network, r.timings.geometry};
  return out;
}

}  // namespace

MatcherOptions::MatcherOptions() {
  const MatchSettings match;  // what `oanet match` binds its options to
  device = backends::DeviceChoice{}.name;
  features = match.sift.features;
  max_size = match.sift.max_size;
  use_ratio = use_mutual = kFromCheckpoint;
  ransac = match.ransac;
  ransac_threshold = match.ransac_options.threshold;
  ransac_probability = match.ransac_options.probability;
  ransac_iterations = match.ransac_options.iterations;
}

// A loaded model with the settings it matches with (its side channels).
struct RunningModel {
  backends::LoadedModel loaded;
  MatchSettings settings;
};

// The models `oanet match` chooses from (host/match/default_model.h): the primary, loaded by the
// constructor, and the fundamental-mode one shipped beside the default, loaded on the first pair
// without K.
struct Matcher::Impl {
  MatchModels models;
  backends::DeviceChoice device;
  int use_ratio = kFromCheckpoint, use_mutual = kFromCheckpoint;
  MatchSettings settings;  // without the filters, which are each model's
  RunningModel model;
  std::optional<RunningModel> fundamental;

  RunningModel load(const std::string& checkpoint) const {
    RunningModel m{backends::load_model(checkpoint, device, use_ratio, use_mutual), settings};
    m.settings.filters = m.loaded.filters;
    return m;
  }
  // The model of a pair, as model_for_pair chooses it for `oanet match`.
  const RunningModel& model_for(bool knows_both) {
    const std::string& chosen = model_for_pair(models, knows_both);
    if (chosen == models.primary) return model;
    if (!fundamental) fundamental = load(chosen);
    return *fundamental;
  }
  MatchOutput run_putative(const PutativeMatches& m, const std::optional<CameraPair>& cameras,
                           const std::string& where) {
    const RunningModel& chosen = model_for(cameras.has_value());
    MatchOutput out =
        public_output(match_putative(*chosen.loaded.backend, m, cameras, chosen.settings, where));
    out.checkpoint = chosen.loaded.checkpoint;
    return out;
  }
  // Both match_images: |path0|, |path1| empty for images in memory (no EXIF).
  MatchOutput run_images(const cv::Mat& pixels0, const cv::Mat& pixels1,
                         const std::optional<CameraIntrinsics>& K0,
                         const std::optional<CameraIntrinsics>& K1, const std::string& path0,
                         const std::string& path1, const std::string& name0,
                         const std::string& name1) {
    ImageIntrinsics k0 = known_intrinsics(K0, "K0", path0, pixels0.size());
    ImageIntrinsics k1 = known_intrinsics(K1, "K1", path1, pixels1.size());
    const RunningModel& chosen = model_for(knows_both(k0, k1));
    const std::optional<CameraPair> cameras = complete_cameras(
        k0, pixels0.size(), k1, pixels1.size(), chosen.loaded.backend->config().use_fundamental);
    MatchOutput out = public_output(oanet::match_images(*chosen.loaded.backend, pixels0, pixels1,
                                                        cameras, chosen.settings, name0, name1));
    out.k_source0 = k_source_name(k0.source);
    out.k_source1 = k_source_name(k1.source);
    out.checkpoint = chosen.loaded.checkpoint;
    return out;
  }
};

Matcher::Matcher(const MatcherOptions& o) {
  impl_ = translate_errors([&] {
    auto impl = std::make_unique<Impl>();
    impl->device.name = o.device;
    impl->device.precision = o.precision;
    impl->use_ratio = o.use_ratio;
    impl->use_mutual = o.use_mutual;
    OANET_CHECK(o.features >= 8, "MatcherOptions::features must be at least 8, got ", o.features);
    const RansacOptions ransac{o.ransac_threshold, o.ransac_probability, o.ransac_iterations};
    ransac.validate();  // before the model is read
    impl->settings.sift.features = o.features;
    impl->settings.sift.max_size = o.max_size;
    impl->settings.ransac = o.ransac;
    impl->settings.ransac_options = ransac;
    impl->models = match_models(o.checkpoint.empty() ? std::nullopt : std::optional(o.checkpoint));
    impl->model = impl->load(impl->models.primary);
    return impl;
  });
}

Matcher::~Matcher() = default;
Matcher::Matcher(Matcher&&) noexcept = default;
Matcher& Matcher::operator=(Matcher&&) noexcept = default;

const std::string& Matcher::device() const { return impl_->model.loaded.device; }

MatchOutput Matcher::match_images(const std::string& image0, const std::string& image1,
                                  const std::optional<CameraIntrinsics>& K0,
                                  const std::optional<CameraIntrinsics>& K1) {
  return translate_errors([&] {
    const std::uint64_t limit = impl_->settings.sift.max_pixels;
    const cv::Mat pixels0 = load_image(image0, limit), pixels1 = load_image(image1, limit);
    return impl_->run_images(pixels0, pixels1, K0, K1, image0, image1, image0, image1);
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
    return impl_->run_putative(nearest_neighbour_matches(f0, f1), cameras, "match_features");
  });
}

MatchOutput Matcher::match_correspondences(const Correspondences& c,
                                           const std::optional<CameraIntrinsics>& K0,
                                           const std::optional<CameraIntrinsics>& K1) {
  return translate_errors([&] {
    const std::optional<CameraPair> cameras = cameras_of(K0, K1);
    OANET_CHECK(c.points0.size() == c.points1.size(), "match_correspondences: ", c.points0.size(),
                " points0 but ", c.points1.size(), " points1");
    PutativeMatches m;
    m.keypoints0 = cv_points(c.points0);
    m.keypoints1 = cv_points(c.points1);
    m.index0.resize(c.points0.size());
    for (std::size_t i = 0; i < m.index0.size(); ++i) m.index0[i] = static_cast<int>(i);
    m.index1 = m.index0;
    m.ratio = c.ratio;
    m.mutual = c.mutual;
    return impl_->run_putative(m, cameras, "match_correspondences");
  });
}

namespace {

cv::Mat image_of(const ImageView& v, const char* name) {
  OANET_CHECK(v.pixels != nullptr && v.width > 0 && v.height > 0, name, ": an empty image (",
              v.width, " x ", v.height, " pixels)");
  OANET_CHECK(v.channels == 1 || v.channels == 3, name, ": ", v.channels,
              " channels; give 3 (BGR) or 1 (grey)");
  return cv::Mat(v.height, v.width, v.channels == 3 ? CV_8UC3 : CV_8UC1,
                 const_cast<std::uint8_t*>(v.pixels));  // read only
}

// |input| as putative matches joining row i's two points, with the side channels |filters| take.
PutativeMatches putative_rows(const FilterInput& input, const DataOptions& filters,
                              const std::string& where) {
  const std::size_t columns = static_cast<std::size_t>(filters.side_channels());
  OANET_CHECK(input.xy.size() % 4 == 0, where, ": ", input.xy.size(),
              " correspondence values, not N x 4 (x0, y0, x1, y1)");
  const std::size_t n = input.xy.size() / 4;
  OANET_CHECK(static_cast<std::int64_t>(n) >= kMinCorrespondences, where, ": ", n,
              " correspondences, at least ", kMinCorrespondences, " are needed");
  OANET_CHECK(input.side.size() == n * columns, where, ": ", input.side.size(),
              " side-channel values for ", n, " correspondences; the model takes ", columns,
              " per correspondence");
  PutativeMatches m;
  m.keypoints0.reserve(n);
  m.keypoints1.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    m.keypoints0.emplace_back(input.xy[4 * i], input.xy[4 * i + 1]);
    m.keypoints1.emplace_back(input.xy[4 * i + 2], input.xy[4 * i + 3]);
  }
  m.index0.resize(n);
  for (std::size_t i = 0; i < n; ++i) m.index0[i] = static_cast<int>(i);
  m.index1 = m.index0;
  for (std::size_t k = 0; k < input.side.size(); ++k)
    OANET_CHECK(std::isfinite(input.side[k]), where, ": side channel ", k % columns,
                " of correspondence ", k / columns, " is ", input.side[k], ", not finite");
  for (std::size_t i = 0; i < n; ++i) {
    const float* row = input.side.data() + i * columns;
    if (filters.use_ratio == 2) m.ratio.push_back(*row++);
    if (filters.use_mutual == 2) m.mutual.push_back(*row);
  }
  return m;
}

FilterOutput filter_output(const MatchResult& r) {
  FilterOutput out;
  out.logits.assign(r.logits.begin(), r.logits.end());
  out.weights.assign(r.weights.begin(), r.weights.end());
  out.inlier = r.inlier;
  out.ransac_inlier = r.ransac_inlier;
  out.inliers = static_cast<std::size_t>(r.inliers());
  out.calibrated = r.calibrated;
  out.E = r.E;
  out.F = r.F;
  out.pose_ok = r.pose.ok;
  out.pose_failure = r.pose_failure;
  out.R = r.pose.R;
  out.t = r.pose.t;
  out.timings = {0, 0, r.timings.network, r.timings.geometry};
  return out;
}

}  // namespace

MatchOutput Matcher::match_images(const ImageView& image0, const ImageView& image1,
                                  const std::optional<CameraIntrinsics>& K0,
                                  const std::optional<CameraIntrinsics>& K1) {
  return translate_errors([&] {
    const cv::Mat pixels0 = image_of(image0, "image0"), pixels1 = image_of(image1, "image1");
    return impl_->run_images(pixels0, pixels1, K0, K1, "", "", "image0", "image1");
  });
}

FilterOutput Matcher::filter(const FilterInput& input) {
  return std::move(filter(std::vector<FilterInput>{input}).front());
}

std::vector<FilterOutput> Matcher::filter(const std::vector<FilterInput>& pairs) {
  return translate_errors([&] {
    OANET_CHECK(!pairs.empty(), "filter: no pairs given");
    // Every row goes to the network: the side channels stay, the 1 (filter) flags go.
    MatchSettings settings = impl_->model.settings;
    if (settings.filters.use_ratio == 1) settings.filters.use_ratio = 0;
    if (settings.filters.use_mutual == 1) settings.filters.use_mutual = 0;
    std::vector<PutativePair> putative;
    putative.reserve(pairs.size());
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const std::string where =
          pairs.size() == 1 ? std::string("filter") : detail::concat("filter pair ", i);
      std::optional<CameraPair> cameras;
      try {
        cameras = cameras_of(pairs[i].K0, pairs[i].K1);
      } catch (const Error& e) {
        throw Error(where + ": " + e.what());
      }
      putative.push_back({putative_rows(pairs[i], settings.filters, where), cameras, where});
    }
    std::vector<FilterOutput> out;
    for (const MatchResult& r :
         match_putative_batch(*impl_->model.loaded.backend, putative, settings))
      out.push_back(filter_output(r));
    return out;
  });
}

std::vector<std::string> Matcher::side_channels() const {
  std::vector<std::string> names;
  if (impl_->model.loaded.filters.use_ratio == 2) names.emplace_back("ratio");
  if (impl_->model.loaded.filters.use_mutual == 2) names.emplace_back("mutual");
  return names;
}

const std::string& Matcher::checkpoint() const { return impl_->model.loaded.checkpoint; }

}  // namespace oanet
