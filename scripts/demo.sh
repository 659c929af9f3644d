#!/usr/bin/env bash
# Sets up a fresh machine and runs the main job on the shared sample data (README's first
# command): install packages, build, compress every motion into one archive, extract one
# motion back, and verify the archive against the originals.
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-../shared/data}
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target mocapz
mkdir -p out
./build/src/mocapz compress "$data" -o out/db.mcz.h5
./build/src/mocapz extract out/db.mcz.h5 --motion cmu/09/09_06 -o out/09_06.amc
./build/src/mocapz verify out/db.mcz.h5 --against "$data" | tail -n 1
echo "archive: out/db.mcz.h5 ($(stat -c %s out/db.mcz.h5) bytes); try: ./build/src/mocapz info out/db.mcz.h5"
