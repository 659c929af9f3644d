#!/usr/bin/env bash
# Runs every benchmark on the shared data and regenerates README.md's tables from the results
# (bench/results/*.md, each with its command, machine and date), and the sweep plot.
#   bash scripts/run_benchmarks.sh      (after a release build in build/)
set -euo pipefail
cd "$(dirname "$0")/.."
out=bench/results
work_txt=$(mktemp)
mkdir -p "$out"
machine="$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(free -g | awk '/Mem:/ {print $2}') GiB, $(date -u +%Y-%m-%d)"
stamp() { echo "Command: \`$1\` — release build, $machine."; echo; }
{ stamp "build/bench/bench_parse ../shared/data 3"; build/bench/bench_parse ../shared/data 3; } > "$out/parse.md"
{ stamp "build/bench/bench_codec ../shared/data/cmu ../shared/data/cmu-bvh"; build/bench/bench_codec ../shared/data/cmu ../shared/data/cmu-bvh; } > "$out/codec.md"
{ stamp "build/bench/bench_codec --set tolerance_cm=2 ../shared/data/cmu ../shared/data/cmu-bvh"; build/bench/bench_codec --set tolerance_cm=2 ../shared/data/cmu ../shared/data/cmu-bvh; } > "$out/codec-2cm.md"
speed_archive=$(mktemp --suffix=.mcz.h5)
build/src/mocapz compress ../shared/data -o "$speed_archive" > /dev/null 2>&1
{ stamp "build/bench/bench_speed ../shared/data 2 build/src/mocapz"; build/bench/bench_speed ../shared/data 2 build/src/mocapz; echo;
  echo "Decode by stage and one extract split by phase: \`build/bench/bench_decode ARCHIVE 3\` on that archive:"; echo;
  build/bench/bench_decode "$speed_archive" 3 | sed "s|$speed_archive|shared-data archive|"; } > "$out/speed.md"
rm -f "$speed_archive"
{ stamp "build/bench/bench_layouts"; build/bench/bench_layouts; } > "$out/layouts.md"
bash bench/run_scaling.sh ../shared/data "1 2 4 8" > /dev/null
bash bench/run_baselines.sh ../shared/data/cmu "0.1 0.5 1 2" > /dev/null
build/src/mocapz sweep configs/sweep-default.json -o "$out/sweep-default" > "$work_txt"
{ stamp "build/src/mocapz sweep configs/sweep-default.json -o bench/results/sweep-default"; grep '^|' "$work_txt"; } > "$out/sweep.md"
rm -f "$work_txt"
python3 scripts/readme_tables.py
