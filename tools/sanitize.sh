#!/usr/bin/env bash
# The CPU-labelled test suites built with AddressSanitizer and UndefinedBehaviorSanitizer
# (-DOANET_SANITIZE=ON, in build-sanitize/), then run; any report fails the run. Not in .ci/run:
# the instrumented build and run take far longer than the suite's budget on a 2-core machine;
# run it before each release and after changes to file readers or memory handling.
#
#   bash tools/sanitize.sh [CTEST_REGEX]     # default: every cpu-labelled test
#
# Leaks inside the Vulkan driver, the loader and the validation layer are theirs and suppressed
# (tools/sanitize_lsan.supp); a leak in our code is reported.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DOANET_SANITIZE=ON \
  -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache >/dev/null
nice -n 19 cmake --build build-sanitize -j"$(nproc)" --target oanet test_core test_geometry \
  test_reference test_data test_eval test_cli test_train
# The Vulkan drivers and layers stay loaded to the end: the loader unloads them with the last
# instance, and LeakSanitizer then cannot name the module their leaks came from ("<unknown
# module>"), so the suppressions below would miss them (the tests that train on Vulkan in-process
# showed it). Preloading them needs ASan's link-order check off (its runtime is then not first).
vulkan=/usr/share/vulkan
drivers=$(cat "$vulkan"/icd.d/*.json "$vulkan"/implicit_layer.d/*.json \
              "$vulkan"/explicit_layer.d/VkLayer_khronos_validation.json 2>/dev/null |
          sed -n 's/.*"library_path": *"\([^"]*\)".*/\1/p' |
          while read -r lib; do [ -e "$lib" ] || [[ "$lib" != */* ]] && echo "$lib"; done | paste -sd:)
[ -n "$drivers" ] && export LD_PRELOAD=$drivers
export ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:strict_string_checks=1
ASAN_OPTIONS+=:check_initialization_order=1:verify_asan_link_order=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$(pwd)/tools/sanitize_lsan.supp:print_suppressions=0
args=(-L cpu --output-on-failure -j1)
[ $# -gt 0 ] && args+=(-R "$1")
nice -n 19 ctest --test-dir build-sanitize "${args[@]}"
