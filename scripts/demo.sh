#!/usr/bin/env bash
# Sets up a fresh machine and runs mocapz on the shared sample data (README's first command).
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-../shared/data}
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target mocapz
./build/src/mocapz info "$data"
