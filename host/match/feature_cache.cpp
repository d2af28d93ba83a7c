#include "host/match/feature_cache.h"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include "base/error.h"

namespace oanet {
namespace {

std::shared_ptr<const ImageRecord> extract(const std::string& path, const SiftOptions& sift) {
  const auto start = std::chrono::steady_clock::now();
  auto record = std::make_shared<ImageRecord>();
  record->path = path;
  const cv::Mat image = load_image(path, sift.max_pixels);
  record->size = image.size();
  record->features = extract_sift(image, sift, path);
  record->exif = image_intrinsics(std::nullopt, path, record->size);
  record->extraction_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return record;
}

}  // namespace

std::size_t ImageRecord::bytes() const {
  return sizeof(ImageRecord) + path.size() + features.points.size() * sizeof(cv::Point2f) +
         features.descriptors.total() * features.descriptors.elemSize();
}

std::string image_cache_key(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code error;
  const std::uintmax_t size = fs::file_size(path, error);
  OANET_CHECK(!error, "image '", path, "' does not exist or cannot be read (", error.message(),
              "): check the images folder and the names in the pairs file");
  const auto modified = fs::last_write_time(path, error).time_since_epoch().count();
  OANET_CHECK(!error, "image '", path, "': its modification time cannot be read (", error.message(),
              ")");
  return path + '\n' + std::to_string(size) + '\n' + std::to_string(modified);
}

FeatureCache::FeatureCache(std::size_t max_bytes, SiftOptions sift)
    : max_bytes_(max_bytes), sift_(sift) {}

std::shared_ptr<const ImageRecord> FeatureCache::get(const std::string& path) {
  const std::string key = image_cache_key(path);
  std::promise<std::shared_ptr<const ImageRecord>> promise;
  Result result;
  bool extract_here = false;
  {
    std::lock_guard lock(mutex_);
    if (auto it = entries_.find(key); it != entries_.end()) {
      ++stats_.hits;
      recent_.splice(recent_.begin(), recent_, it->second.recent);
      result = it->second.result;
    } else {
      ++stats_.misses;
      ++stats_.extractions[path];
      recent_.push_front(key);
      result = promise.get_future().share();
      entries_.emplace(key, Entry{result, 0, recent_.begin()});
      extract_here = true;
    }
  }
  if (!extract_here) return result.get();  // waits for the extracting thread; rethrows its error
  std::shared_ptr<const ImageRecord> record;
  try {
    record = extract(path, sift_);
  } catch (...) {
    promise.set_exception(std::current_exception());
    return result.get();
  }
  promise.set_value(record);
  std::lock_guard lock(mutex_);
  stats_.extraction_ms += record->extraction_ms;
  if (auto it = entries_.find(key); it != entries_.end()) {
    it->second.bytes = record->bytes();
    bytes_ += it->second.bytes;
    stats_.peak_bytes = std::max(stats_.peak_bytes, bytes_);
    keep_within_bound();
  }
  return record;
}

void FeatureCache::keep_within_bound() {
  for (auto it = recent_.end(); bytes_ > max_bytes_ && it != recent_.begin();) {
    --it;
    const auto entry = entries_.find(*it);
    if (entry->second.bytes == 0) continue;  // still extracting, or a kept failure
    bytes_ -= entry->second.bytes;
    ++stats_.dropped;
    entries_.erase(entry);
    it = recent_.erase(it);
  }
}

FeatureCache::Stats FeatureCache::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace oanet
