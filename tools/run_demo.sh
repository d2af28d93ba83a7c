#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job on built-in defaults.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup_debian.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
./build/oanet devices
./build/oanet demo
