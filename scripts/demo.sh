#!/usr/bin/env bash
# The README's first command: builds vcalibd and runs it on a simulated drive (camera and CAN bus).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja > /dev/null
cmake --build build -j"$(nproc)" --target vcalibd
exec build/bin/vcalibd --config systemd/examples/sim-demo.yaml --progress "$@"
