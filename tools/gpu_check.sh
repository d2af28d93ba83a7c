#!/usr/bin/env bash
# One check of a GPU machine (Debian or Ubuntu with a vendor Vulkan driver), in under 8 minutes:
# installs what is missing, builds, runs the Vulkan tests, `oanet devices`, `oanet tune`, the
# benchmarks and a profile of the fast mode, and writes every log into one folder with summary.tsv (each step's exit
# code and seconds; 124 = it ran out of time, "skipped" = no time was left for it). A failing step
# does not stop the later ones.
#
#   bash tools/gpu_check.sh [OUTPUT_DIR]   # default: $OUT if set, else ./gpu-check-<UTC date>
#
# GPU_CHECK_QUICK=1 shrinks the benchmarks and runs a few Vulkan tests only, for a slow device
# (lavapipe); GPU_CHECK_BUILD_DIR (default build) is the CMake build folder, relative to the repo.
set -uo pipefail
out="${1:-${OUT:-gpu-check-$(date -u +%Y%m%d-%H%M%S)}}"
if ! mkdir -p "$out"; then
  echo "gpu_check: cannot create the output folder $out" >&2
  exit 2
fi
out="$(cd "$out" && pwd)"
cd "$(dirname "$0")/.." || exit 2
build="${GPU_CHECK_BUILD_DIR:-build}"
jobs="$(nproc)"
deadline=$((SECONDS + 465))  # 7¾ minutes for every step together, the kill grace included

if [ "${GPU_CHECK_QUICK:-0}" = 1 ]; then
  ctest_args=(-R '^(DeviceInfoTest|MatmulTest|PeakFmaTest)\.')
  matmul_args=(--repeats 1)
  model_args=(--batches 1 --points 256 --repeats 1)
  profile_args=(--batches 2 --points 256)
else
  ctest_args=()
  matmul_args=()
  model_args=(--batches "1,32")
  profile_args=(--batches 32)
fi

printf 'step\texit_code\tseconds\tlog\n' >"$out/summary.tsv"
failures=0

# step NAME CAP_SECONDS LOG COMMAND…: runs COMMAND with its output in LOG, under a time limit of
# CAP_SECONDS or what is left before the deadline, whichever is less; records it in summary.tsv.
step() {
  local name=$1 cap=$2 log=$3
  shift 3
  local left=$((deadline - SECONDS))
  if ((left < 10)); then
    printf '%s\tskipped\t0\t%s\n' "$name" "$log" >>"$out/summary.tsv"
    echo "gpu_check: $name skipped (no time left)"
    failures=$((failures + 1))
    return
  fi
  local limit=$((cap < left ? cap : left)) start=$SECONDS rc=0
  echo "gpu_check: $name (at most ${limit} s) -> $log"
  timeout --kill-after=5 "$limit" "$@" >"$out/$log" 2>&1 || rc=$?
  printf '%s\t%s\t%s\t%s\n' "$name" "$rc" "$((SECONDS - start))" "$log" >>"$out/summary.tsv"
  if ((rc != 0)); then
    echo "gpu_check: $name failed with exit code $rc (see $log)"
    failures=$((failures + 1))
  fi
}

# The machine: OS, CPU, compiler, the Vulkan and NVIDIA views of the GPU, the commit.
describe_machine() {
  echo "GPU_CHECK_QUICK=${GPU_CHECK_QUICK:-0}"
  cat /etc/os-release
  uname -a
  nproc
  free -m
  git log -1 --format='commit %H (%cd)' 2>/dev/null || echo "not a git checkout"
  git status --short 2>/dev/null | head -n 20
  c++ --version 2>/dev/null | head -n 1
  cmake --version 2>/dev/null | head -n 1
  dpkg-query -W -f='${Package} ${Version}\n' libvulkan1 mesa-vulkan-drivers \
    vulkan-validationlayers 'nvidia-driver*' 'libnvidia-gl*' 2>/dev/null
  ls /usr/share/vulkan/icd.d /etc/vulkan/icd.d 2>/dev/null
}

# Without Mesa installed but with some Vulkan driver present, the driver is the vendor's: do not
# install Mesa beside it (tools/setup_debian.sh, OANET_SKIP_MESA).
vendor_driver_only() {
  ! dpkg-query -W -f='${Status}' mesa-vulkan-drivers 2>/dev/null | grep -q "install ok installed" &&
    { compgen -G "/usr/share/vulkan/icd.d/*.json" >/dev/null ||
      compgen -G "/etc/vulkan/icd.d/*.json" >/dev/null; }
}

# tools/setup_debian.sh as root: directly, or through sudo when it needs no password.
install_missing() {
  if [ "$(id -u)" -eq 0 ]; then
    bash tools/setup_debian.sh
  elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
    sudo -n OANET_SKIP_MESA="${OANET_SKIP_MESA:-0}" bash tools/setup_debian.sh
  else
    bash tools/setup_debian.sh  # says which packages are missing, if any
  fi
}

export -f describe_machine install_missing  # steps run them under timeout, in a child bash
echo "gpu_check: writing everything to $out"
step machine 30 machine.txt bash -c describe_machine
if command -v nvidia-smi >/dev/null; then step nvidia-smi 30 nvidia-smi.txt nvidia-smi; fi
vendor_driver_only && export OANET_SKIP_MESA=1
step setup 210 setup.log bash -c install_missing  # a fresh machine spends most of its time here
if command -v vulkaninfo >/dev/null; then
  step vulkaninfo 30 vulkaninfo.txt vulkaninfo --summary
fi
step configure 60 configure.log cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
step build 210 build.log cmake --build "$build" -j"$jobs"
step devices 30 devices.txt "$build/oanet" devices
step ctest-vulkan 180 ctest.log ctest --test-dir "$build" -L vulkan "${ctest_args[@]}" \
  --output-on-failure -j"$jobs" --output-junit "$out/ctest.xml"
# The tuning on the network's products: every candidate's GFLOP/s, and where the device has
# cooperative-matrix fragments half mode's forward product on the tiles and on them.
step tune 60 tune.txt "$build/oanet" tune
step bench-matmul 60 bench_matmul.txt "$build/oanet" bench matmul "${matmul_args[@]}"
# Its default modes: fast, exact, and half where the device has float16 maps.
step bench-model 150 bench_model.txt "$build/oanet" bench model --device vulkan "${model_args[@]}"
# Where a fast step's GPU time goes, per layer and per kernel: what the next kernels are designed
# from.
step profile-fast 60 profile_fast.txt "$build/oanet" bench model --device vulkan \
  --precision fast --profile --repeats 1 "${profile_args[@]}"

echo
column -t -s $'\t' "$out/summary.tsv" 2>/dev/null || cat "$out/summary.tsv"
echo "gpu_check: $failures step(s) failed or skipped; everything is in $out:"
ls "$out"
((failures == 0))
