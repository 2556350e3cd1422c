#!/usr/bin/env bash
# The whole main job on a fresh Debian 12 machine: install what is missing, build, train a
# circuit on the default task and show the result.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)"
scripts/demo.sh build/ncp runs/quickstart
