#!/usr/bin/env bash
# Installs what is missing, builds with warnings as errors, and runs the whole test suite under the
# Khronos validation layer (any validation message fails the test).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup_debian.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DOANET_WERROR=ON
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)"
