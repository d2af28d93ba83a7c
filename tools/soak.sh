#!/usr/bin/env bash
# Soak test: a long `oanet train` run of a small model on Vulkan, with the process's resident memory
# and the device memory it holds sampled throughout. After the warm-up both must stay flat within
# a tolerance (default 2 MB); prints a table of samples and a verdict, exit 1 on growth.
#
#   bash tools/soak.sh [STEPS] [OUT_DIR]      # default 10000 steps, build-soak/
#
# The model is the issue's small one (C 32, K 16, B 8) validating and checkpointing every 100
# steps, so any per-validation or per-checkpoint growth shows many times over. The variables
# SOAK_WARMUP (steps, default 1000), SOAK_TOLERANCE_KB (2048), SOAK_DEVICE (vulkan) and
# SOAK_SAMPLE_S (seconds between samples, 2) adjust it. Needs build/oanet (README).
# Device memory: the runtime's own figure (OANET_MEMORY_TRACE=1 prints it whenever it grows), and
# nvidia-smi's per-process figure where there is one.
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-10000}
out=${2:-build-soak}
warmup=${SOAK_WARMUP:-1000}
tolerance_kb=${SOAK_TOLERANCE_KB:-2048}
device=${SOAK_DEVICE:-vulkan}
interval=${SOAK_SAMPLE_S:-2}
[ -x build/oanet ] || { echo "soak: build/oanet is missing; build the project first" >&2; exit 1; }
rm -rf "$out" && mkdir -p "$out"
build/oanet synth "$out/train.h5" --pairs 64 --points 256 --min-points 128 --seed 1 >/dev/null
build/oanet synth "$out/val.h5" --pairs 16 --points 256 --min-points 128 --seed 2 >/dev/null

OANET_MEMORY_TRACE=1 build/oanet train --device "$device" --data "$out/train.h5" \
  --val "$out/val.h5" --out "$out/run" --net_channels 32 --clusters 16 --train_batch_size 8 \
  --train_iter "$steps" --val_intv 100 --save_intv 100 >"$out/train.out" 2>"$out/train.err" &
pid=$!
trap 'kill $pid 2>/dev/null || true' EXIT

# One sample: seconds, steps done (the training log's last row), RSS KiB, device bytes (runtime),
# device MiB (nvidia-smi, or -).
samples=$out/samples.tsv
echo -e "seconds\tstep\trss_kb\tdevice_bytes\tnvidia_mib" >"$samples"
start=$(date +%s)
while kill -0 $pid 2>/dev/null; do
  rss=$(awk '/^VmRSS/ {print $2}' /proc/$pid/status 2>/dev/null || true)
  [ -n "$rss" ] || break
  step=$(tail -n 1 "$out/run/training_log.csv" 2>/dev/null | cut -d, -f1 || true)
  [[ "$step" =~ ^[0-9]+$ ]] || step=0
  dev=$(grep -o '[0-9]* bytes$' "$out/train.err" 2>/dev/null | tail -n 1 | cut -d' ' -f1 || true)
  nv=-
  if command -v nvidia-smi >/dev/null; then
    nv=$(nvidia-smi --query-compute-apps=pid,used_memory --format=csv,noheader,nounits 2>/dev/null |
         awk -F', ' -v p=$pid '$1 == p {print $2}' || true)
    nv=${nv:--}
  fi
  echo -e "$(( $(date +%s) - start ))\t$step\t$rss\t${dev:-0}\t$nv" >>"$samples"
  sleep "$interval"
done
trap - EXIT
wait $pid || { echo "soak: oanet train failed:" >&2; tail -n 5 "$out/train.err" >&2; exit 1; }

# Verdict: the spread of RSS and device memory over the samples after the warm-up.
awk -F'\t' -v warmup="$warmup" -v tol="$tolerance_kb" -v steps="$steps" '
  NR == 1 { next }
  { n++; if ($2 + 0 >= warmup) { m++; if (m == 1 || $3 < lo) lo = $3; if (m == 1 || $3 > hi) hi = $3;
      if (m == 1 || $4 < dlo) dlo = $4; if (m == 1 || $4 > dhi) dhi = $4; first = first ? first : $3; last = $3 } }
  END {
    if (m < 2) { printf "soak: only %d samples after the warm-up of %d steps\n", m, warmup; exit 1 }
    printf "soak: %d steps, %d samples (%d after step %d)\n", steps, n, m, warmup
    printf "  RSS after warm-up: first %.1f MiB, last %.1f MiB, min %.1f, max %.1f (spread %d KiB)\n",
           first / 1024, last / 1024, lo / 1024, hi / 1024, hi - lo
    printf "  device memory after warm-up: min %d bytes, max %d bytes (spread %d KiB)\n",
           dlo, dhi, (dhi - dlo) / 1024
    ok = (hi - lo <= tol) && ((dhi - dlo) / 1024 <= tol)
    printf "  verdict: %s (tolerance %d KiB)\n", ok ? "FLAT" : "GROWING", tol
    exit ok ? 0 : 1
  }' "$samples"
