#!/usr/bin/env bash
# The README's first command: builds the vcalib tool and runs vcalibd's runtime on a simulated drive
# (`vcalib simulate`: simulated camera and CAN bus; vcalibd itself has no simulator).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja > /dev/null
cmake --build build -j"$(nproc)" --target vcalib
exec build/bin/vcalib simulate --config systemd/examples/sim-demo.yaml "$@"
