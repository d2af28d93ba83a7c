#include "tools/cli/mpi_ranks.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <thread>

#ifdef OANET_HAVE_MPI
#include <mpi.h>
#endif

#include "tools/cli/exit_codes.h"

namespace oanet::cli {

using namespace parallel;
namespace {

bool has_env(const char* name) {
  const char* value = std::getenv(name);
  return value && *value;
}

SingleRank& single_rank() {
  static SingleRank single;
  return single;
}

#ifdef OANET_HAVE_MPI

using Clock = std::chrono::steady_clock;

std::string mpi_error_text(int code) {
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  return std::string(text, static_cast<std::size_t>(length));
}

// Point-to-point exchanges with a deadline, so that a rank that died or hangs is named instead of
// waited for: the blocking collectives of MPI would wait forever.
class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  }
  void configure(const RankOptions& options) { options_ = options; }

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  CollectiveStats stats() const override { return stats_; }

  std::vector<double> allgather(std::span<const double> mine, std::string_view what) override {
    std::vector<double> all(mine.size() * static_cast<std::size_t>(size_));
    exchange(mine.data(), mine.size_bytes(), all.data(), what);
    return all;
  }

  void sum(std::span<float> values, double scale, std::string_view what) override {
    if (options_.reduction == Reduction::kMpi) {
      const Clock::time_point start = Clock::now();
      MPI_Request request;
      check(MPI_Iallreduce(MPI_IN_PLACE, values.data(), count_of(values.size_bytes(), what),
                           MPI_FLOAT, MPI_SUM, MPI_COMM_WORLD, &request),
            what);
      std::vector<MPI_Request> requests{request};
      wait(requests, {}, what);
      if (scale != 1.0)
        for (float& v : values) v = static_cast<float>(scale * v);
      account(values.size_bytes(), start);
      return;
    }
    std::vector<float> all(values.size() * static_cast<std::size_t>(size_));
    exchange(values.data(), values.size_bytes(), all.data(), what);
    for (std::size_t i = 0; i < values.size(); ++i) {
      double total = 0;
      for (int r = 0; r < size_; ++r) total += all[static_cast<std::size_t>(r) * values.size() + i];
      values[i] = static_cast<float>(scale * total);
    }
  }

 private:
  int count_of(std::size_t bytes, std::string_view what) const {
    if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw RankFailure(detail::concat("rank ", rank_, ": collective '", what, "' of ", bytes,
                                       " bytes is beyond MPI's int count"));
    return static_cast<int>(bytes);
  }

  void check(int code, std::string_view what) const {
    if (code != MPI_SUCCESS)
      throw RankFailure(detail::concat("rank ", rank_, ": collective '", what,
                                       "' failed: ", mpi_error_text(code)));
  }

  void account(std::size_t bytes, Clock::time_point start) {
    ++stats_.calls;
    stats_.bytes_sent += static_cast<std::int64_t>(bytes) * (size_ - 1);
    stats_.seconds += std::chrono::duration<double>(Clock::now() - start).count();
  }

  // |bytes| of |mine| to every other rank; rank r's into out + r·bytes. Sends and receives are
  // matched by a tag that counts the collectives (all ranks call them in the same order).
  void exchange(const void* mine, std::size_t bytes, void* out, std::string_view what) {
    const Clock::time_point start = Clock::now();
    const int count = count_of(bytes, what);
    auto* slots = static_cast<unsigned char*>(out);
    std::memcpy(slots + static_cast<std::size_t>(rank_) * bytes, mine, bytes);
    const int tag = static_cast<int>(sequence_++ % 32768);  // MPI guarantees tags up to 32767
    std::vector<MPI_Request> requests;
    std::vector<int> peers;  // the rank each request receives from; -1 for sends
    for (int peer = 0; peer < size_; ++peer) {
      if (peer == rank_) continue;
      MPI_Request request;
      check(MPI_Irecv(slots + static_cast<std::size_t>(peer) * bytes, count, MPI_BYTE, peer, tag,
                      MPI_COMM_WORLD, &request),
            what);
      requests.push_back(request);
      peers.push_back(peer);
      check(MPI_Isend(mine, count, MPI_BYTE, peer, tag, MPI_COMM_WORLD, &request), what);
      requests.push_back(request);
      peers.push_back(-1);
    }
    wait(requests, peers, what);
    account(bytes, start);
  }

  // Polls |requests| until all complete, sleeping between polls so that a waiting rank leaves the
  // cores to the ones computing; past the timeout, a RankFailure naming the ranks not heard from.
  void wait(std::vector<MPI_Request>& requests, const std::vector<int>& peers,
            std::string_view what) {
    const Clock::time_point deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(options_.timeout_seconds));
    std::vector<bool> done(requests.size(), false);
    std::size_t remaining = requests.size();
    std::vector<int> indices(requests.size());
    int polls = 0;
    while (remaining > 0) {
      int completed = 0;
      check(MPI_Testsome(static_cast<int>(requests.size()), requests.data(), &completed,
                         indices.data(), MPI_STATUSES_IGNORE),
            what);
      if (completed == MPI_UNDEFINED) break;
      for (int i = 0; i < completed; ++i) done[static_cast<std::size_t>(indices[i])] = true;
      remaining -= static_cast<std::size_t>(completed);
      if (remaining == 0) break;
      if (Clock::now() > deadline) throw timed_out(done, peers, what);
      if (completed == 0 && ++polls > 200) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }

  RankFailure timed_out(const std::vector<bool>& done, const std::vector<int>& peers,
                        std::string_view what) const {
    std::string missing;
    for (std::size_t i = 0; i < peers.size(); ++i)
      if (!done[i] && peers[i] >= 0)
        missing += (missing.empty() ? "" : ", ") + std::to_string(peers[i]);
    const std::string whom = missing.empty() ? std::string("every rank (--reduction mpi does not say which)")
                                             : "rank " + missing;
    return RankFailure(detail::concat(
        "rank ", rank_, ": no answer from ", whom, " within ", options_.timeout_seconds,
        " s in collective '", what, "': that rank died or hangs (--rank-timeout sets the wait)"));
  }

  int rank_ = 0, size_ = 1;
  RankOptions options_;
  CollectiveStats stats_;
  std::uint64_t sequence_ = 0;
};

std::unique_ptr<MpiCommunicator>& mpi_world() {
  static std::unique_ptr<MpiCommunicator> world;
  return world;
}

#endif  // OANET_HAVE_MPI

}  // namespace

Communicator& ranks_for(const std::string& command, RankOptions options,
                        const std::string& reduction, std::int64_t batch,
                        const std::string& batch_option) {
  options.reduction = parse_reduction(reduction);
  OANET_CHECK(options.timeout_seconds > 0, "--rank-timeout must be positive, not ",
              options.timeout_seconds);
  configure_ranks(options);
  Communicator& ranks = world();
  if (batch % ranks.size() != 0)
    throw UsageError(detail::concat(command, ": ", batch_option, " ", batch,
                                    " does not split into ", ranks.size(),
                                    " equal shards: make it a multiple of the rank count"));
  return ranks;
}

bool launched_by_mpi() {
  return has_env("OMPI_COMM_WORLD_SIZE") || has_env("PMI_SIZE") || has_env("PMIX_RANK");
}

#ifdef OANET_HAVE_MPI

bool mpi_built() { return true; }

void start_ranks() {
  if (!launched_by_mpi() || mpi_world()) return;
  int provided = 0;
  // Collectives run on the thread that drives the device (host steps of rt::Graph).
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  mpi_world() = std::make_unique<MpiCommunicator>();
}

Communicator& world() {
  if (mpi_world()) return *mpi_world();
  return single_rank();
}

void configure_ranks(const RankOptions& options) {
  if (mpi_world()) mpi_world()->configure(options);
}

int end_ranks(int exit_code) {
  if (!mpi_world()) return exit_code;
  // 128 + a signal: every rank stopped after the same step (Trainer), so all of them finalize.
  const bool failed = exit_code != 0 && exit_code < 128;
  if (failed && mpi_world()->size() > 1) {
    std::fflush(nullptr);
    MPI_Abort(MPI_COMM_WORLD, exit_code);
  }
  mpi_world().reset();
  MPI_Finalize();
  return exit_code;
}

#else

bool mpi_built() { return false; }

void start_ranks() {
  OANET_CHECK(!launched_by_mpi(),
              "this oanet was built without MPI, so it cannot run as one of several ranks: "
              "configure with -DOANET_MPI=ON (Debian: libopenmpi-dev) and rebuild");
}

Communicator& world() { return single_rank(); }

void configure_ranks(const RankOptions&) {}

int end_ranks(int exit_code) { return exit_code; }

#endif

}  // namespace oanet::cli
