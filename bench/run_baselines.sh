#!/usr/bin/env bash
# Baselines measured in the same run on the same files (docs/METHOD.md §6.3, issue 5): gzip -9,
# xz -9 and zstd -19 of the motion text, float32 of every channel, and mocapz at several
# tolerances. Prints one Markdown table and writes it, with machine and command, to
# bench/results/baselines-<folder>.md. "decode frames/s": the general-purpose tools'
# decompression of the text (no parsing), mocapz's decode to joint angles on one core
# (build/bench/bench_decode on the archive).
#   bash bench/run_baselines.sh [folder=../shared/data/cmu] [tolerances="0.1 0.5 1 2"]
set -euo pipefail
cd "$(dirname "$0")/.."
folder=${1:-../shared/data/cmu}
tolerances=${2:-"0.1 0.5 1 2"}
mocapz=build/src/mocapz
[ -x "$mocapz" ] || { echo "build first: cmake --build build" >&2; exit 2; }
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT

# The motion text, concatenated in name order (what the general-purpose tools compress).
find "$folder" -type f \( -iname '*.amc' -o -iname '*.bvh' \) | LC_ALL=C sort > "$work/files"
xargs cat < "$work/files" > "$work/all.txt"
text=$(stat -c %s "$work/all.txt")
"$mocapz" info --json "$folder" > "$work/info.json"
read -r seconds values frames < <(python3 -c '
import json, sys
j = json.load(open(sys.argv[1]))
print(j["total"]["seconds"], sum(m["frames"] * m["dofs"] for m in j["motions"]), sum(m["frames"] for m in j["motions"]))' "$work/info.json")

row() {  # row METHOD BYTES SECONDS DECODE_FRAMES_PER_S [RMS MAX]
  python3 - "$@" "$text" "$values" "$seconds" <<'PY'
import sys
method, size, secs, decode = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
rms, mx = (sys.argv[5], sys.argv[6]) if len(sys.argv) > 8 else ("0 (lossless)", "0 (lossless)")
text, values, seconds = int(sys.argv[-3]), int(sys.argv[-2]), float(sys.argv[-1])
print(f"| {method} | {size} | {text/size:.1f}:1 | {values*4/size:.1f}:1 | {size/seconds/1000:.2f} | {rms} | {mx} | {secs} | {decode} |")
PY
}
# timed CMD...: runs CMD, leaves its wall time (s) in $work/elapsed
timed() {
  local s rc=0
  s=$(date +%s.%N)
  "$@" || rc=$?
  python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.2f}')" "$s" "$(date +%s.%N)" > "$work/elapsed"
  return $rc
}

# Decode frames/s (one core) of $work/a.mcz.h5, from bench_decode's table.
decode_rate() { build/bench/bench_decode "$work/a.mcz.h5" 1 | awk -F'|' 'NR == 3 {gsub(/ /, "", $(NF-1)); print $(NF-1)}'; }  # its last column

{
  echo "| method | bytes | ratio vs text | ratio vs float32 | KB per s of motion | RMS cm | max cm | compress s | decode frames/s |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|"
  row "text ($(wc -l < "$work/files") files)" "$text" "-" "-"
  row "float32 of every channel" "$((values * 4))" "-" "-"
  for tool in "gzip -9" "xz -9" "zstd -19"; do
    timed sh -c "$tool -c < '$work/all.txt' > '$work/out.bin'"
    compress_s=$(cat "$work/elapsed")
    timed sh -c "${tool% *} -dc < '$work/out.bin' > /dev/null"
    row "$tool" "$(stat -c %s "$work/out.bin")" "$compress_s" "$(awk -v f="$frames" -v s="$(cat "$work/elapsed")" 'BEGIN { if (s < 0.001) s = 0.001; printf "%.0f", f / s }')"
  done
  # The reference paper's plain method: K-means + PCA on raw clip frames, a fixed number of
  # components, no corrections (its error is whatever PCA leaves).
  # Without fix-ups its motions are over the tolerance: compress says so and exits 7 (the
  # archive is written), which is what this row measures.
  for p in 16 64; do
    status=0
    timed "$mocapz" compress "$folder" -o "$work/a.mcz.h5" --set bezier=0 --set fixups=0 --set clip_frames=8 \
      --set fixed_components=$p > "$work/summary" 2>/dev/null || status=$?
    [ "$status" -eq 0 ] || [ "$status" -eq 7 ] || { echo "compress failed (exit $status)" >&2; exit 1; }
    read -r rms mx < <(awk -F'|' '/^\| [0-9]/ {gsub(/ /, "", $9); gsub(/ /, "", $11); print $9, $11}' "$work/summary")
    row "paper's plain method, $p components" "$(stat -c %s "$work/a.mcz.h5")" "$(cat "$work/elapsed")" "$(decode_rate)" "$rms" "$mx"
  done
  for tol in $tolerances; do
    timed "$mocapz" compress "$folder" -o "$work/a.mcz.h5" --set tolerance_cm="$tol" > "$work/summary" 2>/dev/null
    read -r rms mx < <(awk -F'|' '/^\| [0-9]/ {gsub(/ /, "", $9); gsub(/ /, "", $11); print $9, $11}' "$work/summary")
    row "mocapz, tolerance $tol cm" "$(stat -c %s "$work/a.mcz.h5")" "$(cat "$work/elapsed")" "$(decode_rate)" "$rms" "$mx"
  done
} > "$work/table.md"
cat "$work/table.md"
name=$(basename "$folder")
{
  echo "Command: \`bash bench/run_baselines.sh $folder \"$tolerances\"\` — release build, $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(date -u +%Y-%m-%d)."
  echo
  cat "$work/table.md"
} > "bench/results/baselines-$name.md"
