#include "runtime/matmul_tuner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "runtime/errors.h"
#include "runtime/graph.h"
#include "runtime/matmul_tuning_cache.h"

namespace oanet::rt {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// One shape's operands, allocated and filled once for every candidate: float32 for the plain
// product, or the product of float16 maps (float16 B and C, a bias: what the cooperative
// kernel serves).
struct Operands {
  Buffer a, b, c, bias;
  Element maps = Element::kFloat32;  // of B and C
};

std::uint64_t stored_floats(std::uint64_t rows, std::uint64_t cols, std::uint32_t stride,
                            std::uint32_t batch) {
  return std::uint64_t{stride} * (batch - 1) + rows * cols;
}

// A value the tuner fills operands with, in both element types: sums stay far from overflow and
// denormals.
struct Fill {
  float value;
  std::uint16_t float16_bits;
};
constexpr Fill kQuarter{0.25f, 0x3400}, kHalf{0.5f, 0x3800};

// |count| elements of |maps|, every one |fill|.
Buffer filled(Context& ctx, std::uint64_t count, Element maps, Fill fill) {
  if (maps == Element::kFloat32) {
    Buffer buffer = ctx.allocate_array<float>(count);
    ctx.upload(buffer, std::vector<float>(count, fill.value));
    return buffer;
  }
  Buffer buffer = ctx.allocate((count * 2 + 15) / 16 * 16);
  const std::vector<std::uint16_t> bits(count, fill.float16_bits);
  ctx.upload(buffer, bits.data(), count * 2);
  return buffer;
}

BufferRange maps_range(const Buffer& buffer, Element maps) {
  return element_range(buffer, maps, 0, buffer.size_bytes() / element_bytes(maps));
}

Operands operands_for(Context& ctx, const MatmulOp& op, Element maps) {
  const std::uint64_t a = stored_floats(op.m, op.k, op.batch_stride_a, op.batch);
  const std::uint64_t b = stored_floats(op.k, op.n, op.batch_stride_b, op.batch);
  const std::uint64_t c = std::uint64_t{op.m} * op.n * op.batch;
  return {filled(ctx, a, Element::kFloat32, kHalf), filled(ctx, b, maps, kQuarter),
          filled(ctx, c, maps, kHalf), filled(ctx, op.m, Element::kFloat32, kHalf), maps};
}

// The tuner times the plain product with packed operands (the caller's strides for shared ones).
MatmulOp timed_shape(const MatmulOp& shape) {
  MatmulOp op;
  op.m = shape.m;
  op.n = shape.n;
  op.k = shape.k;
  op.batch = shape.batch;
  op.transpose_a = shape.transpose_a;
  op.transpose_b = shape.transpose_b;
  op.batch_stride_a = shape.batch_stride_a;
  op.batch_stride_b = shape.batch_stride_b;
  return op;
}

// One (candidate, shape) pair: its recorded graph (null where the candidate cannot run) and the
// seconds of each timed run.
struct Trial {
  std::unique_ptr<Graph> graph;
  std::vector<double> seconds;
};

// Records |config| on |op| and runs it once (compiling the pipeline, touching the memory); null
// when the configuration cannot run there.
std::unique_ptr<Graph> recorded(Context& ctx, const MatmulOp& op, const Operands& o,
                                const MatmulConfig& config) {
  GraphOptions options;
  options.profile = ctx.device().timestamp_period_ns > 0.0f;  // time the dispatch alone
  try {
    auto graph = std::make_unique<Graph>(ctx, options);
    const BufferRange bias = whole(o.bias);
    MatmulOp with_bias = op;
    if (o.maps == Element::kFloat16) with_bias.epilogue.bias = &bias;
    record_matmul(*graph, with_bias, whole(o.a), maps_range(o.b, o.maps), maps_range(o.c, o.maps),
                  &config);
    graph->run();
    return graph;
  } catch (const oanet::Error&) {
    return nullptr;
  }
}

// One timed run of |t|'s graph.
void time_once(Trial& t) {
  const auto start = Clock::now();
  t.graph->run();
  t.seconds.push_back(t.graph->profiling() ? t.graph->timings().at(0).milliseconds * 1e-3
                                           : seconds_since(start));
}

// Geometric mean of |gflops| over the shapes |which|; 0 if the candidate failed any of them.
double mean_rate(const std::vector<double>& gflops, const std::vector<std::size_t>& which) {
  double log_sum = 0.0;
  for (std::size_t s : which) {
    if (gflops.at(s) <= 0.0) return 0.0;
    log_sum += std::log(gflops[s]);
  }
  return std::exp(log_sum / double(which.size()));
}

// The candidate with the best mean rate over |which|.
const MatmulCandidateTiming& best_on(const MatmulTuning& t, const std::vector<std::size_t>& which) {
  return *std::max_element(t.candidates.begin(), t.candidates.end(),
                           [&](const MatmulCandidateTiming& x, const MatmulCandidateTiming& y) {
                             return mean_rate(x.gflops, which) < mean_rate(y.gflops, which);
                           });
}

// Sets |t|'s overall choice, and a class's own where it is more than 10% faster on that class
// (less is within the noise of a shared machine).
void choose(MatmulTuning& t, const std::string& device_name) {
  std::vector<std::size_t> all(t.shapes.size());
  for (std::size_t s = 0; s < all.size(); ++s) all[s] = s;
  const MatmulCandidateTiming& overall = best_on(t, all);
  OANET_CHECK(mean_rate(overall.gflops, all) > 0.0,
              "matmul tuning: no candidate ran every shape on ", device_name);
  t.overall = overall.config;
  for (std::size_t cls = 0; cls < t.per_class.size(); ++cls) {
    std::vector<std::size_t> mine;
    for (std::size_t s : all)
      if (transpose_class(t.shapes[s]) == cls) mine.push_back(s);
    if (mine.empty()) continue;
    const MatmulCandidateTiming& own = best_on(t, mine);
    if (mean_rate(own.gflops, mine) > 1.1 * mean_rate(overall.gflops, mine))
      t.per_class[cls] = own.config;
  }
}

// Times |candidates| on |shapes| (products of |maps|), round-robin, and returns each one's rates;
// counts the timed dispatches into |timed_runs|.
std::vector<MatmulCandidateTiming> time_candidates(Context& ctx,
                                                   const std::vector<MatmulOp>& shapes,
                                                   const std::vector<MatmulConfig>& candidates,
                                                   Element maps, int repeats, double budget_seconds,
                                                   std::uint64_t& timed_runs) {
  std::vector<Operands> operands;
  for (const MatmulOp& shape : shapes) operands.push_back(operands_for(ctx, shape, maps));
  // Every pair is recorded first, then timed round-robin, so that a change of load on a shared
  // machine falls on every candidate alike rather than on whichever ran then.
  const auto start = Clock::now();
  std::vector<Trial> trials;  // candidate-major
  for (const MatmulConfig& config : candidates)
    for (std::size_t s = 0; s < shapes.size(); ++s)
      trials.push_back({recorded(ctx, shapes[s], operands[s], config), {}});
  for (int round = 0; round < repeats && (round == 0 || seconds_since(start) < budget_seconds);
       ++round)
    for (Trial& trial : trials)
      if (trial.graph) {
        time_once(trial);
        ++timed_runs;
      }
  std::vector<MatmulCandidateTiming> timings;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    MatmulCandidateTiming timing{candidates[c], {}};
    for (std::size_t s = 0; s < shapes.size(); ++s) {
      const Trial& trial = trials[c * shapes.size() + s];
      timing.gflops.push_back(trial.graph ? matmul_flops(shapes[s]) * 1e-9 / median(trial.seconds)
                                          : 0.0);
    }
    timings.push_back(std::move(timing));
  }
  return timings;
}

}  // namespace

std::vector<MatmulConfig> matmul_candidates(const DeviceInfo& d) {
  std::vector<MatmulConfig> candidates;
  const bool texels = d.max_texel_buffer_elements > 0;
  if (d.type == VK_PHYSICAL_DEVICE_TYPE_CPU) {
    // Lanes along N sharing rows; 32 rows is the most NIR unrolls (more falls off a cliff). With
    // texel operands loads are cheap enough for smaller tiles (fewer spilled accumulators) to
    // compete; the storage-buffer kernel stays as the reference.
    const MatmulConfig best = register_blocked_config(d);
    const std::uint32_t lanes = best.wg_x;
    candidates = {best,
                  {lanes, 1, 32, 8, 0, texels},
                  {lanes, 1, 32, 16, 0, texels},
                  {lanes, 1, 32, 16, 0, false}};
  } else {
    const MatmulConfig base = shared_tiled_config(d);
    candidates = {base,
                  {16, 16, 8, 8, std::max(base.bk / 2, 8u)},
                  {16, 8, 4, 8, base.bk},
                  {8, 8, 4, 4, base.bk},
                  {base.wg_x, base.wg_y, base.tm, base.tn, base.bk, texels}};
  }
  // Duplicates (a texel twin where the device has no texel buffers) are timed once.
  std::vector<MatmulConfig> unique;
  for (const MatmulConfig& c : candidates)
    if (std::find(unique.begin(), unique.end(), c) == unique.end()) unique.push_back(c);
  candidates = std::move(unique);
  std::erase_if(candidates, [&](const MatmulConfig& c) {
    try {
      check_matmul_config(c, d);
      return false;
    } catch (const oanet::Error&) {
      return true;
    }
  });
  return candidates;
}

MatmulTuning tune_matmul(Context& ctx, const std::vector<MatmulOp>& shapes,
                         const std::vector<MatmulConfig>& candidates, int repeats,
                         double budget_seconds) {
  OANET_CHECK(!shapes.empty() && !candidates.empty() && repeats >= 1,
              "matmul tuning needs shapes, candidates and at least one repeat (got ", shapes.size(),
              ", ", candidates.size(), ", ", repeats, ")");
  MatmulTuning t;
  t.key = matmul_tuning_key(ctx.device());
  for (const MatmulOp& shape : shapes) t.shapes.push_back(timed_shape(shape));
  t.candidates = time_candidates(ctx, t.shapes, candidates, Element::kFloat32, repeats,
                                 budget_seconds, t.timed_runs);
  choose(t, ctx.device().name);
  if (ctx.device().supports_cooperative_matrix() && ctx.device().supports_float16())
    tune_cooperative(ctx, t, Cooperative::kNvidia, repeats, budget_seconds);
  return t;
}

void tune_cooperative(Context& ctx, MatmulTuning& t, Cooperative kind, int repeats,
                      double budget_seconds) {
  std::vector<MatmulOp> forward;
  for (const MatmulOp& shape : t.shapes)
    if (transpose_class(shape) == 0) forward.push_back(shape);
  if (forward.empty()) return;
  MatmulConfig tiles = t.config_for(forward.front()), cooperative = tiles;
  tiles.cooperative = Cooperative::kNone;
  cooperative.cooperative = kind;
  t.float16_products = time_candidates(ctx, forward, {tiles, cooperative}, Element::kFloat16,
                                       repeats, budget_seconds, t.timed_runs);
  std::vector<std::size_t> all(forward.size());
  for (std::size_t s = 0; s < all.size(); ++s) all[s] = s;
  const bool faster = mean_rate(t.float16_products[1].gflops, all) >
                      1.1 * mean_rate(t.float16_products[0].gflops, all);
  t.overall.cooperative = faster ? kind : Cooperative::kNone;
  for (auto& own : t.per_class)
    if (own) own->cooperative = t.overall.cooperative;
}

MatmulTuning tuned_matmul_config(Context& ctx, const MatmulTuningOptions& options) {
  const std::string path = options.cache_path == "-"    ? std::string()
                           : options.cache_path.empty() ? matmul_tuning_cache_path()
                                                        : options.cache_path;
  if (!options.force && !path.empty())
    if (auto cached = read_matmul_tuning(path, ctx.device())) return *cached;
  MatmulTuning tuning =
      tune_matmul(ctx, options.shapes,
                  options.candidates.empty() ? matmul_candidates(ctx.device()) : options.candidates,
                  options.repeats, options.budget_seconds);
  if (path.empty()) return tuning;
  try {
    write_matmul_tuning(path, ctx.device(), tuning);
  } catch (const oanet::Error& e) {
    std::fprintf(stderr, "oanet: %s; the matmul choice is used but not cached\n", e.what());
  }
  return tuning;
}

}  // namespace oanet::rt
