// `oanet bench <what>`: one function per benchmark, each in its own bench_<what>.cpp, dispatched
// by cmd_bench.cpp. Each prints medians (and --json) and returns an exit code.
#pragma once
#include "tools/cli/commands.h"

namespace oanet::cli {

int run_bench_matmul(const Args& args);  // bench_matmul.cpp
int run_bench_model(const Args& args);   // bench_model.cpp

}  // namespace oanet::cli
