#!/usr/bin/env bash
# Fuzzes the readers of untrusted files with libFuzzer under ASan+UBSan, one harness at a time.
#
#   bash tools/fuzz.sh [SECONDS] [HARNESS...]   # default 60 s each, every harness
#   bash tools/fuzz.sh --regress                # only replay fuzz/regressions (seconds, exit 1 on a crash)
#   FUZZ_NO_BUILD=1 bash tools/fuzz.sh …        # use the harnesses already in build-fuzz/
#   FUZZ_KEEP_GOING=1 bash tools/fuzz.sh …      # fork mode: record every finding and go on (for a
#                                               # known, unfixed finding that would stop each run)
#   FUZZ_TIMEOUT=S                              # seconds before an input counts as a hang (120; a
#                                               # loaded machine starves nice -n 19 for many seconds)
#
# Harnesses (fuzz/*.cpp): fuzz_dump_reader, fuzz_checkpoint_reader, fuzz_pairs_file, fuzz_image_file,
# fuzz_parity_fixture. Needs clang and libFuzzer (bash tools/setup_fuzz.sh) and the normal build
# (build/oanet, for the seeds). The sanitized build goes to build-fuzz/, the seeds and the growing
# corpus to build-fuzz/corpus/<harness>/; a finding is written to build-fuzz/findings/<harness>/ and
# the run stops with exit 1: fix it, then commit the file under fuzz/regressions/<harness>/.
# Runs under nice -n 19, so it can share a machine.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
harnesses=(fuzz_dump_reader fuzz_checkpoint_reader fuzz_pairs_file fuzz_image_file fuzz_parity_fixture)
regress=0
seconds=60
if [ "${1:-}" = --regress ]; then regress=1; shift; fi
if [[ "${1:-}" =~ ^[0-9]+$ ]]; then seconds=$1; shift; fi
[ $# -gt 0 ] && harnesses=("$@")

command -v clang++ >/dev/null || { echo "fuzz: clang++ is missing (bash tools/setup_fuzz.sh)" >&2; exit 1; }
[ -x build/oanet ] || { echo "fuzz: build/oanet is missing; build the project first (README)" >&2; exit 1; }

# FUZZ_NO_BUILD=1 runs the harnesses as built (e.g. while build-fuzz/ builds another one).
if [ "${FUZZ_NO_BUILD:-0}" != 1 ]; then
  cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DOANET_FUZZ=ON \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ >/dev/null
  nice -n 19 cmake --build build-fuzz -j"$(nproc)" --target "${harnesses[@]}"
fi

# Seeds: what synth and train write, and the shipped fixtures.
seeds=build-fuzz/seeds
if [ ! -e "$seeds/done" ]; then
  rm -rf "$seeds" && mkdir -p "$seeds"/{dump,checkpoint,fixture}
  build/oanet synth "$seeds/dump/synth.h5" --pairs 2 --points 24 --seed 1 >/dev/null
  build/oanet synth "$seeds/dump/varied.h5" --pairs 3 --points 40 --min-points 8 --seed 2 >/dev/null
  build/oanet train --data "$seeds/dump/synth.h5" --val "$seeds/dump/synth.h5" --out "$seeds/run" \
    --device cpu --net_channels 4 --clusters 2 --net_depth 4 --train_iter 2 --train_batch_size 1 \
    --val_intv 1 --save_intv 1 >/dev/null
  cp "$seeds/run/checkpoint_last.h5" "$seeds/checkpoint/trained.h5"
  cp tests/fixtures/*.h5 "$seeds/fixture/"
  touch "$seeds/done"
fi
seed_dir() {
  case $1 in
    fuzz_dump_reader) echo "$seeds/dump" ;;
    fuzz_checkpoint_reader) echo "$seeds/checkpoint" ;;
    fuzz_pairs_file) echo fuzz/seeds/pairs_file ;;
    fuzz_image_file) echo fuzz/seeds/image_file ;;
    fuzz_parity_fixture) echo "$seeds/fixture" ;;
  esac
}

export TMPDIR=${TMPDIR:-/tmp}
# HDF5's own leak on corrupt object headers (fuzz/hdf5_lsan.supp says which and why). The
# suppression names an HDF5 function, so allocation stacks must be unwound through HDF5, which has
# no frame pointers: the slow unwinder (fewer executions per second, but a leak's stack is whole).
export LSAN_OPTIONS=suppressions=$root/fuzz/hdf5_lsan.supp:print_suppressions=0
export ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}fast_unwind_on_malloc=0
status=0
for h in "${harnesses[@]}"; do
  regressions=fuzz/regressions/$h
  mkdir -p "$regressions"
  if [ "$regress" = 1 ]; then
    files=("$regressions"/*)
    [ -e "${files[0]}" ] || { echo "fuzz: $h: no regression inputs"; continue; }
    echo "fuzz: $h: replaying ${#files[@]} regression inputs"
    build-fuzz/fuzz/"$h" -runs=1 "${files[@]}" >/dev/null 2>"build-fuzz/$h.regress.log" ||
      { echo "fuzz: $h: a regression input fails (build-fuzz/$h.regress.log)" >&2; status=1; }
    continue
  fi
  corpus=build-fuzz/corpus/$h
  findings=build-fuzz/findings/$h
  mkdir -p "$corpus" "$findings"
  seed=$(seed_dir "$h")
  max_len=$(find "$seed" "$regressions" -type f -printf '%s\n' | sort -n | tail -1)
  echo "fuzz: $h for $seconds s (seeds $seed, max_len $max_len)"
  keep_going=()
  [ "${FUZZ_KEEP_GOING:-0}" = 1 ] &&
    keep_going=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  if ! nice -n 19 build-fuzz/fuzz/"$h" "$corpus" "$seed" "$regressions" "${keep_going[@]}" \
      -max_total_time="$seconds" -max_len="$max_len" -timeout="${FUZZ_TIMEOUT:-120}" -rss_limit_mb=2048 \
      -artifact_prefix="$findings/" -print_final_stats=1 >"build-fuzz/$h.log" 2>&1; then
    echo "fuzz: $h: FINDING, see build-fuzz/$h.log and $findings/" >&2
    status=1
  else
    grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb|^INFO: fuzzed for|crashes: [0-9]" \
      "build-fuzz/$h.log" | tail -n 3 | tr '\n' ' '
    echo
    # slow-unit-* files only record the slowest input; they are not findings.
    found=$(find "$findings" -type f \( -name 'crash-*' -o -name 'timeout-*' -o -name 'oom-*' \
            -o -name 'leak-*' \) | wc -l)
    [ "$found" -eq 0 ] || { echo "fuzz: $h: $found findings in $findings/" >&2; status=1; }
  fi
  rm -f "$TMPDIR"/oanet_fuzz_*
done
exit $status
