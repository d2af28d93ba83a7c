#!/usr/bin/env bash
# The extra Debian packages of tools/fuzz.sh (clang with libFuzzer and its OpenMP runtime); the
# project itself builds without them (tools/setup_debian.sh). Run as root; a no-op when present.
set -euo pipefail
bash "$(dirname "$0")/setup_debian.sh"
packages=(clang libfuzzer-14-dev libclang-rt-14-dev libomp-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "setup_fuzz: installing ${missing[*]}"
[ "$(id -u)" -eq 0 ] || { echo "setup_fuzz: installing needs root: ${missing[*]}" >&2; exit 1; }
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
