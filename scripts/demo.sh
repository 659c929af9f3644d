#!/usr/bin/env bash
# Sets up a fresh machine and runs the main job (README's first command): install packages,
# build, compress every motion into one archive, extract one motion back, verify the archive
# against the originals, write a viewer page, and read the archive from Python.
#   bash scripts/demo.sh [FOLDER]   (default: the bundled sample, tests/fixtures/sample)
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-tests/fixtures/sample}
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
targets=(mocapz)
if grep -q '^MOCAPZ_PYTHON:BOOL=ON' build/CMakeCache.txt && [ -f /usr/include/pybind11/pybind11.h ]; then targets+=(mocapz_python); fi
cmake --build build -j"$(nproc)" --target "${targets[@]}"
mkdir -p out
./build/src/mocapz compress "$data" -o out/db.mcz.h5
first=$(./build/src/mocapz info out/db.mcz.h5 --json | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["motion_list"][0]["name"])')
./build/src/mocapz extract out/db.mcz.h5 --motion "$first" -o out/extracted/
./build/src/mocapz verify out/db.mcz.h5 --against "$data" | tail -n 1
# Against its original: the file it was compressed from, which view finds by itself.
./build/src/mocapz view out/db.mcz.h5 --motion "$first" -o out/view.html \
  || echo "demo: no viewer page (this build has no viewer: node and npm are needed at build time)"
if [ -e build/python ] && ls build/python/mocapz*.so >/dev/null 2>&1; then
  PYTHONPATH=build/python /usr/bin/python3 -c '
import mocapz
a = mocapz.open("out/db.mcz.h5")
m = a.motions[0]
p = a.positions(m.name)
worst = m.error["max_cm"]
print(f"python: {len(a)} motions; {m.name}: positions {p.shape} (frames, joints, xyz cm), stored max error {worst:.3f} cm")'
fi
echo "archive: out/db.mcz.h5 ($(stat -c %s out/db.mcz.h5) bytes); out/extracted/ holds $first; open out/view.html in a browser; try: ./build/src/mocapz info out/db.mcz.h5"
