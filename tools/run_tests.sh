#!/usr/bin/env bash
# Installs what is missing, builds with warnings as errors, and runs the whole test suite under the
# Khronos validation layer (any validation message fails the test).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup_debian.sh
# OANET_MPI=ON: the data-parallel tests (tests/parallel, mpirun on lavapipe) must run, not skip.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DOANET_WERROR=ON -DOANET_MPI=ON
cmake --build build -j"$(nproc)"
# The Vulkan side of the run, for the log: shader compiler, driver, validation layer, device limits.
echo "glslangValidator: $(glslangValidator --version 2>/dev/null | head -n1)"
echo "mesa-vulkan-drivers: $(dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null || echo missing)"
echo "vulkan-validationlayers: $(dpkg-query -W -f='${Version}' vulkan-validationlayers 2>/dev/null || echo missing)"
build/oanet devices || echo "run_tests: no usable Vulkan device; the tests labelled vulkan will fail" >&2
ctest --test-dir build --output-on-failure -j"$(nproc)"
