#!/usr/bin/env bash
# Installs every Debian package the project uses, only those that are missing. Run as root on
# Debian 12 (bookworm); a no-op when everything is there.
# OANET_SKIP_MESA=1 leaves out mesa-vulkan-drivers, for a machine whose Vulkan driver is not Mesa's
# (NVIDIA's, AMDVLK): tools/gpu_check.sh sets it there, where Mesa would only add lavapipe.
set -euo pipefail
packages=(
  build-essential cmake pkg-config git
  libvulkan-dev vulkan-tools vulkan-validationlayers glslang-tools
  libeigen3-dev libopenblas-dev libopencv-dev libhdf5-dev hdf5-tools libexif-dev
  googletest libgtest-dev libcli11-dev nlohmann-json3-dev
  libopenmpi-dev openmpi-bin
  colmap libsqlite3-dev
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest
)
[ "${OANET_SKIP_MESA:-0}" = 1 ] || packages+=(mesa-vulkan-drivers)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: these Debian packages are missing and installing them needs root: ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# Vulkan: without a GPU driver, Mesa's lavapipe (mesa-vulkan-drivers) is the device; the suite runs
# under VK_LAYER_KHRONOS_validation (vulkan-validationlayers). Say so when either is absent.
compgen -G "/usr/share/vulkan/icd.d/*.json" >/dev/null || compgen -G "/etc/vulkan/icd.d/*.json" >/dev/null ||
  echo "setup: no Vulkan driver found (install mesa-vulkan-drivers, or the GPU vendor's driver)" >&2
[ -e /usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json ] ||
  echo "setup: VK_LAYER_KHRONOS_validation not found; tests will run without validation" >&2
