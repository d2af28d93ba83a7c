// Choosing the matmul configuration of a device by measurement: every candidate of the device's
// class (runtime/matmul.h: register-blocked on CPU devices, shared-memory tiles on GPUs) is timed
// on the caller's representative shapes (the runtime knows no network: the caller passes its
// products), and the fastest wins, overall and per operand-transpose class where that pays. The
// choice and what was measured are cached per device (runtime/matmul_tuning_cache.h).
//
//   rt::MatmulTuningOptions options;
//   options.shapes = {...};                                        // the products to serve
//   const rt::MatmulTuning tuning = rt::tuned_matmul_config(ctx, options);  // cached or measured
//   rt::record_matmul(graph, op, a, b, c, &tuning.config_for(op));
#pragma once
#include <string>
#include <vector>

#include "runtime/context.h"
#include "runtime/matmul_tuning.h"

namespace oanet::rt {

struct MatmulTuningOptions {
  std::vector<MatmulOp> shapes;          // m, n, k, batch and transposes; operands are packed
  std::vector<MatmulConfig> candidates;  // empty: matmul_candidates(the device)
  std::string cache_path;                // empty: matmul_tuning_cache_path(); "-": no cache
  int repeats = 5;               // timed rounds over every candidate and shape (median), after a
                                 // warm-up run that compiles
  double budget_seconds = 10.0;  // no further round starts once this is spent (one always runs)
  bool force = false;            // measure and overwrite even a trusted cached choice
};

// The few configurations worth timing on |device|, each fitted to its limits, the default first
// (their tiles; whether the products of float16 maps take the cooperative kernel is timed
// separately, tune_cooperative).
std::vector<MatmulConfig> matmul_candidates(const DeviceInfo& device);

// Times |candidates| on |shapes| now, round-robin (GPU timestamps of the dispatch where the device
// has them, else wall clock around Graph::run), and chooses. Candidates that cannot run (limits,
// pipeline creation) get 0 GFLOP/s and never win.
MatmulTuning tune_matmul(Context& ctx, const std::vector<MatmulOp>& shapes,
                         const std::vector<MatmulConfig>& candidates, int repeats,
                         double budget_seconds);

// Times the product of float16 maps (float16 B and C, a bias) on |t|'s A·B shapes with the tiles
// chosen for them and with the cooperative kernel of |kind| (runtime/matmul_cooperative.h) into
// t.float16_products, and sets |kind| on every chosen configuration where the kernel is more than
// 10% faster, else kNone. tune_matmul calls it with kNvidia where the device has the extension
// (and float16 maps).
void tune_cooperative(Context& ctx, MatmulTuning& t, Cooperative kind, int repeats,
                      double budget_seconds);

// The trusted cached choice for |ctx|'s device, else tune_matmul's, written to the cache (a cache
// that cannot be written is reported on stderr and the choice is still returned).
MatmulTuning tuned_matmul_config(Context& ctx, const MatmulTuningOptions& options);

}  // namespace oanet::rt
