// The device's FMA ceiling, measured: what `bench matmul` and `bench model` state their rates
// against, in the same run.
#pragma once
#include "runtime/context.h"

namespace oanet::cli {

// GFLOP/s of shaders/runtime/peak_fma.comp (independent FMA chains, 64 FLOPs per invocation per
// iteration), median wall time of |repeats| runs after a warm-up.
double device_ceiling_gflops(rt::Context& ctx, int repeats);

}  // namespace oanet::cli
