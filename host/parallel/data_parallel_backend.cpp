#include "host/parallel/data_parallel_backend.h"

#include <algorithm>

namespace oanet::parallel {
namespace {

template <class T>
std::vector<T> rows(const std::vector<T>& values, std::int64_t first, std::int64_t count,
                    std::int64_t per_sample) {
  if (values.empty()) return {};
  return {values.begin() + first * per_sample, values.begin() + (first + count) * per_sample};
}

// Per stage: classif, geo, l2, precision, recall, loss; then the degenerate count and skipped.
constexpr std::size_t kStageFigures = 6;

std::vector<double> report_figures(const StepReport& report) {
  std::vector<double> v;
  for (const StageLosses& l : report.stages)
    v.insert(v.end(), {l.classif, l.geo, l.l2, l.precision, l.recall, l.loss});
  v.push_back(static_cast<double>(report.degenerate_samples));
  v.push_back(report.skipped ? 1.0 : 0.0);
  return v;
}

}  // namespace

Batch shard_of(const Batch& batch, int rank, int ranks) {
  OANET_CHECK(ranks > 0 && rank >= 0 && rank < ranks, "shard ", rank, " of ", ranks);
  OANET_CHECK(batch.batch % ranks == 0, "a batch of ", batch.batch,
              " pairs does not split into ", ranks,
              " equal shards: make --train_batch_size a multiple of the rank count");
  const std::int64_t size = batch.batch / ranks, first = rank * size, n = batch.points;
  Batch shard;
  shard.batch = size;
  shard.points = n;
  shard.side_channels = batch.side_channels;
  shard.xs = rows(batch.xs, first, size, n * 4);
  shard.ys = rows(batch.ys, first, size, n);
  shard.sides = rows(batch.sides, first, size, n * batch.side_channels);
  shard.Rs = rows(batch.Rs, first, size, 9);
  shard.ts = rows(batch.ts, first, size, 3);
  shard.virt = rows(batch.virt, first, size, std::int64_t{kVirtualPoints} * 4);
  shard.frames = rows(batch.frames, first, size, 1);
  return shard;
}

DataParallelBackend::DataParallelBackend(std::unique_ptr<ModelBackend> replica,
                                         Communicator& ranks)
    : replica_(std::move(replica)), ranks_(ranks) {
  OANET_CHECK(replica_, "no replica to train on");
}

ForwardResult DataParallelBackend::forward(const Batch& batch, bool training) {
  if (!training) return replica_->forward(batch, false);
  const ForwardResult mine = replica_->forward(shard_of(batch, ranks_.rank(), ranks_.size()), true);
  ForwardResult all;
  for (const StageOutput& stage : mine.stages) {
    std::vector<double> values = stage.logits;
    values.insert(values.end(), stage.e_hat.begin(), stage.e_hat.end());
    const std::vector<double> gathered = ranks_.allgather(values, "training-mode forward");
    StageOutput out;
    for (int r = 0; r < ranks_.size(); ++r) {
      const auto start = gathered.begin() + static_cast<std::ptrdiff_t>(r * values.size());
      const auto logits_end = start + static_cast<std::ptrdiff_t>(stage.logits.size());
      out.logits.insert(out.logits.end(), start, logits_end);
      out.e_hat.insert(out.e_hat.end(), logits_end,
                       start + static_cast<std::ptrdiff_t>(values.size()));
    }
    all.stages.push_back(std::move(out));
  }
  const double degenerate = static_cast<double>(mine.degenerate_samples);
  for (double d : ranks_.allgather(std::span<const double>(&degenerate, 1), "degenerate samples"))
    all.degenerate_samples += static_cast<std::int64_t>(d);
  return all;
}

StepReport DataParallelBackend::train_step(const Batch& batch, std::int64_t step,
                                           const LossConfig& loss, const AdamConfig& adam) {
  const StepReport mine =
      replica_->train_step(shard_of(batch, ranks_.rank(), ranks_.size()), step, loss, adam);
  const std::vector<double> figures = report_figures(mine);
  const std::vector<double> all = ranks_.allgather(figures, "step report");
  const std::size_t stages = mine.stages.size(), per_rank = figures.size();
  StepReport report;
  report.stages.resize(stages);
  for (int r = 0; r < ranks_.size(); ++r) {
    const double* v = all.data() + static_cast<std::size_t>(r) * per_rank;
    for (std::size_t s = 0; s < stages; ++s) {
      StageLosses& l = report.stages[s];
      const double* f = v + s * kStageFigures;
      l.classif += f[0] / ranks_.size();
      l.geo += f[1] / ranks_.size();
      l.l2 += f[2] / ranks_.size();
      l.precision += f[3] / ranks_.size();
      l.recall += f[4] / ranks_.size();
      l.loss += f[5] / ranks_.size();
    }
    report.degenerate_samples += static_cast<std::int64_t>(v[stages * kStageFigures]);
    report.skipped = report.skipped || v[stages * kStageFigures + 1] != 0;
  }
  for (const StageLosses& l : report.stages) report.loss_total += l.loss;
  return report;
}

}  // namespace oanet::parallel
