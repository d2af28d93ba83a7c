// What `oanet match` over many pairs computes once per image, kept for every pair the image is
// in: the decoded size, SIFT's keypoints and descriptors, and what its EXIF says about K. Keyed
// by path, file size and modification time (a file rewritten during a run is extracted again),
// bounded in memory (least recently used records are dropped first). Thread-safe: concurrent
// callers of one key wait for a single extraction.
#pragma once
#include <cstdint>
#include <future>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "host/data/sift_matching.h"
#include "host/match/intrinsics_sources.h"

namespace oanet {

struct ImageRecord {
  std::string path;
  cv::Size size;             // as decoded (EXIF orientation applied)
  ImageFeatures features;
  ImageIntrinsics exif;      // kExif with K, or kNone (with a warning when the EXIF was bad)
  double extraction_ms = 0;  // decoding, SIFT and EXIF
  std::size_t bytes() const;
};

class FeatureCache {
 public:
  FeatureCache(std::size_t max_bytes, SiftOptions sift);

  // The record of |path|, extracted on first use or after it was dropped. A failed extraction
  // (a missing or undecodable image: oanet::Error; a blank one: TooFewMatches) is kept and
  // rethrown to every caller, as it would fail again.
  std::shared_ptr<const ImageRecord> get(const std::string& path);

  struct Stats {
    std::map<std::string, std::int64_t> extractions;  // per path, over the cache's life
    std::int64_t hits = 0, misses = 0, dropped = 0;
    std::size_t peak_bytes = 0;
    double extraction_ms = 0;  // summed over the threads that extracted
  };
  Stats stats() const;

 private:
  using Result = std::shared_future<std::shared_ptr<const ImageRecord>>;
  struct Entry {
    Result result;
    std::size_t bytes = 0;  // 0 until ready
    std::list<std::string>::iterator recent;
  };
  void keep_within_bound();  // drops ready entries, least recently used first; holds mutex_

  std::size_t max_bytes_;
  SiftOptions sift_;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, Entry> entries_;
  std::list<std::string> recent_;  // most recently used first
  std::size_t bytes_ = 0;
  Stats stats_;
};

// The key of |path|: the path, its size and its modification time. An oanet::Error naming the
// path when it is not a readable file.
std::string image_cache_key(const std::string& path);

}  // namespace oanet
