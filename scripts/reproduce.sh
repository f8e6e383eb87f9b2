#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install what is missing, build,
# and run the paper protocol (docs/design.md §10) into ./reproduction.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DDUET_BUILD_TESTS=OFF >/dev/null
cmake --build build -j2
./build/experiments/duet reproduce --workers 2 --out reproduction "$@"
