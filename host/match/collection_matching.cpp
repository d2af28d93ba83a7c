#include "host/match/collection_matching.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

#include "base/error.h"
#include "host/match/intrinsics_sources.h"

namespace oanet {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

enum class SlotState { kWaiting, kReady, kSkipped, kFailed, kRun };

// One pair on its way through the run: written once by a thread, then owned by the caller.
struct Slot {
  SlotState state = SlotState::kWaiting;
  std::optional<PreparedPair> prepared;
  PairOutcome outcome;
  std::exception_ptr error;
  double features_ms = 0, matching_ms = 0;
};

using GroupKey = std::pair<std::size_t, std::int64_t>;  // (model, N)

class Run {
 public:
  Run(const std::vector<CollectionPair>& pairs, const std::vector<CollectionModel>& models,
      const CollectionOptions& options)
      : pairs_(pairs),
        models_(models),
        options_(options),
        cache_(options.cache_bytes, options.settings.sift),
        slots_(pairs.size()),
        // Room for a full batch of every model, and for the threads to work ahead.
        window_(4 * static_cast<std::size_t>(options.batch) +
                static_cast<std::size_t>(options.threads)) {
    OANET_CHECK(!models.empty() && models.size() <= 2, "a collection runs 1 or 2 models");
    OANET_CHECK(options.threads >= 1 && options.batch >= 1, "threads and batch must be >= 1");
    for (const CollectionModel& m : models) {
      configs_.push_back(m.backend->config());
      settings_.push_back(options.settings);
      settings_.back().filters = m.filters;
    }
  }
  ~Run() { stop_threads(); }

  CollectionStats run(const std::function<void(PairOutcome&&)>& deliver) {
    const auto start = Clock::now();
    for (int t = 0; t < options_.threads; ++t) threads_.emplace_back([this] { work(); });
    for (std::size_t i = 0; i < pairs_.size(); ++i) {
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [&] { return slots_[i].state != SlotState::kWaiting; });
      }
      Slot& s = slots_[i];
      if (s.state == SlotState::kFailed) std::rethrow_exception(s.error);
      if (s.state == SlotState::kReady) {
        std::vector<std::size_t>& group = groups_[key_of(s)];
        group.push_back(i);
        if (group.size() == static_cast<std::size_t>(options_.batch)) run_group(key_of(s));
      }
      deliver_finished(deliver, i + 1);
      // The oldest unfinished pair waits for others of its N: run its batch as it is, so that
      // what is held stays within the window.
      while (i + 1 - finished_ >= window_) {
        run_group(key_of(slots_[finished_]));
        deliver_finished(deliver, i + 1);
      }
    }
    while (!groups_.empty()) run_group(oldest_group());
    deliver_finished(deliver, pairs_.size());
    stop_threads();
    stats_.cache = cache_.stats();
    stats_.threads = options_.threads;
    stats_.wall_ms = ms_since(start);
    return stats_;
  }

 private:
  static GroupKey key_of(const Slot& s) { return {s.outcome.model, s.prepared->points()}; }

  GroupKey oldest_group() const {
    return std::min_element(
               groups_.begin(), groups_.end(),
               [](const auto& a, const auto& b) { return a.second.front() < b.second.front(); })
        ->first;
  }

  void work() {
    for (;;) {
      std::size_t i;
      {
        std::unique_lock lock(mutex_);
        room_.wait(lock,
                   [&] { return stop_ || next_ >= pairs_.size() || next_ < finished_ + window_; });
        if (stop_ || next_ >= pairs_.size()) return;
        i = next_++;
      }
      Slot s = prepare(i);
      {
        std::lock_guard lock(mutex_);
        slots_[i] = std::move(s);
      }
      ready_.notify_all();
    }
  }

  Slot prepare(std::size_t i) {
    const CollectionPair& p = pairs_[i];
    Slot s;
    s.outcome.index = i;
    try {
      const std::shared_ptr<const ImageRecord> r0 = cache_.get(p.path0);
      const std::shared_ptr<const ImageRecord> r1 = cache_.get(p.path1);
      s.features_ms = r0->extraction_ms + r1->extraction_ms;
      PairOutcome& o = s.outcome;
      o.size0 = r0->size;
      o.size1 = r1->size;
      o.k0 = p.given ? ImageIntrinsics{p.given->K0, KSource::kGiven, "", ""} : r0->exif;
      o.k1 = p.given ? ImageIntrinsics{p.given->K1, KSource::kGiven, "", ""} : r1->exif;
      o.model = models_.size() > 1 && !knows_both(o.k0, o.k1) ? 1 : 0;
      o.cameras = complete_cameras(o.k0, o.size0, o.k1, o.size1, configs_[o.model].use_fundamental);
      if (o.cameras) check_cameras_for_images(*o.cameras, o.size0, o.size1, p.path0, p.path1);
      const auto start = Clock::now();
      const PutativeMatches putative = nearest_neighbour_matches(r0->features, r1->features);
      s.prepared = prepare_pair(configs_[o.model], putative, o.cameras, settings_[o.model],
                                p.path0 + " / " + p.path1);
      s.matching_ms = ms_since(start);
      s.state = SlotState::kReady;
    } catch (const TooFewMatches& e) {
      s.state = SlotState::kSkipped;
      s.outcome.skipped = e.what();
    } catch (const std::exception& e) {
      s.state = SlotState::kFailed;
      s.error = std::make_exception_ptr(Error(p.where + ": " + e.what()));
    }
    return s;
  }

  void run_group(const GroupKey& key) {
    const auto found = groups_.find(key);
    std::vector<PreparedPair*> batch;
    for (const std::size_t i : found->second) batch.push_back(&*slots_[i].prepared);
    const auto start = Clock::now();
    run_network_batch(*models_[key.first].backend, batch,
                      models_[key.first].filters.side_channels());
    stats_.network_ms += ms_since(start);
    ++stats_.batches;
    stats_.pairs_run += static_cast<std::int64_t>(batch.size());
    for (const std::size_t i : found->second) slots_[i].state = SlotState::kRun;
    groups_.erase(found);
  }

  // Finishes and delivers the pairs, in order, up to the first that waits for its batch; only
  // the first |consumed| slots, which the threads no longer write.
  void deliver_finished(const std::function<void(PairOutcome&&)>& deliver, std::size_t consumed) {
    while (finished_ < consumed) {
      Slot& s = slots_[finished_];
      if (s.state != SlotState::kRun && s.state != SlotState::kSkipped) break;
      if (s.state == SlotState::kRun) {
        auto start = Clock::now();
        s.outcome.result = finish_pair(std::move(*s.prepared), settings_[s.outcome.model]);
        stats_.geometry_ms += ms_since(start);
        s.outcome.result->timings.features = s.features_ms;
        s.outcome.result->timings.matching = s.matching_ms;
        stats_.matching_ms += s.matching_ms;
      }
      const auto start = Clock::now();
      deliver(std::move(s.outcome));
      stats_.output_ms += ms_since(start);
      s = Slot();  // frees the pair
      s.state = SlotState::kRun;
      {
        std::lock_guard lock(mutex_);
        ++finished_;
      }
      room_.notify_all();
    }
  }

  void stop_threads() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    room_.notify_all();
    for (std::thread& t : threads_)
      if (t.joinable()) t.join();
    threads_.clear();
  }

  const std::vector<CollectionPair>& pairs_;
  const std::vector<CollectionModel>& models_;
  const CollectionOptions& options_;
  std::vector<ModelConfig> configs_;
  std::vector<MatchSettings> settings_;
  FeatureCache cache_;
  std::vector<Slot> slots_;
  const std::size_t window_;
  std::map<GroupKey, std::vector<std::size_t>> groups_;
  CollectionStats stats_;

  std::mutex mutex_;
  std::condition_variable ready_, room_;
  std::size_t next_ = 0, finished_ = 0;  // finished_: written by the caller, read by the threads
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace

CollectionStats match_collection(const std::vector<CollectionPair>& pairs,
                                 const std::vector<CollectionModel>& models,
                                 const CollectionOptions& options,
                                 const std::function<void(PairOutcome&&)>& deliver) {
  Run run(pairs, models, options);
  return run.run(deliver);
}

}  // namespace oanet
