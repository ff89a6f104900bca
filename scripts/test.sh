#!/usr/bin/env bash
# The README's test command: installs dependencies, builds, runs the whole test suite (CTest + GoogleTest).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
. scripts/compiler-cache.sh
build=${VCALIB_BUILD_DIR:-build}
extra=()
[ "${CI:-}" = "true" ] && extra+=(-DVCALIB_WERROR=ON)
cmake -S . -B "$build" -G Ninja -DVCALIB_BUILD_TESTS=ON "${extra[@]}" "${cache_args[@]}" ${VCALIB_CMAKE_ARGS:-}
cmake --build "$build" -j"$(nproc)"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" ${VCALIB_CTEST_ARGS:-}
