#!/usr/bin/env bash
# How the archive grows with the database (issue 13 item 1): the shared data in subsets (every
# 8th, 4th, 2nd motion in name order, all of it, and all of it twice under other names — an
# upper bound on what repetition in a larger database can give), each compressed for real at
# several K (clusters per topology) and with K chosen by bytes, with the bytes by part. Prints
# one Markdown table and writes it, with machine and command, to bench/results/scaling.md.
#   bash bench/run_scaling.sh [folder=../shared/data] ["K values"="1 2 4 8"] [tolerance_cm=1]
set -euo pipefail
cd "$(dirname "$0")/.."
folder=$(cd "${1:-../shared/data}" && pwd)
ks=${2:-"1 2 4 8"}
tolerance=${3:-1}
mocapz=$PWD/build/src/mocapz
[ -x "$mocapz" ] || { echo "build first: cmake --build build" >&2; exit 2; }
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT

# The motions in name order; a subset links every n-th motion (and an AMC's ASF) into a tree
# of its own, so names stay the shared data's. Hard links, or copies across file systems (the
# job reads a symbolic link's target as the same input as the target itself).
(cd "$folder" && find . -type f \( -iname '*.amc' -o -iname '*.bvh' \) | LC_ALL=C sort) > "$work/motions"
place() { [ -e "$2/$(basename "$1")" ] || ln "$1" "$2/" 2>/dev/null || cp "$1" "$2/"; }
make_subset() {  # make_subset NAME EVERY [COPIES]
  local name=$1 every=$2 copies=${3:-1} i=0 rel dir asf
  while read -r rel; do
    if [ $((i % every)) -eq 0 ]; then
      for c in $(seq 1 "$copies"); do
        dir="$work/$name/copy$c/$(dirname "$rel")"
        mkdir -p "$dir"
        place "$folder/$rel" "$dir/"
        for asf in "$folder/$(dirname "$rel")"/*.asf; do [ -e "$asf" ] && place "$asf" "$dir/"; done
      done
    fi
    i=$((i + 1))
  done < "$work/motions"
}
make_subset eighth 8; make_subset quarter 4; make_subset half 2; make_subset all 1; make_subset twice 1 2

machine="$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(date -u +%Y-%m-%d)"
{
  echo "Command: \`bash bench/run_scaling.sh ${1:-../shared/data} \"$ks\" $tolerance\` — release build, $machine."
  echo
  echo "| subset | motions | hours | K | archive bytes | codebooks | motion streams | bytes/s of motion | ratio vs text | max cm |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
  for subset in eighth quarter half all twice; do
    # Each K fixed (clusters_by_bytes=0), then K chosen by bytes among 1, 2, 4, 8, 16 where the
    # topology has 0.5 × K × dimension clip rows (the default gate, 4, fits K = 1 alone here).
    for k in $ks chosen; do
      if [ "$k" = chosen ]; then set_k=(--set clusters=1 --set clusters_by_bytes=0.5); else set_k=(--set clusters="$k" --set clusters_by_bytes=0); fi
      # From inside $work, the subset named relatively: the archive stores each input's path as
      # given, and mktemp's random folder name would change the deflated manifest by a few bytes.
      (cd "$work" && "$mocapz" compress "$subset" -o a.mcz.h5 -q "${set_k[@]}" --set tolerance_cm="$tolerance") \
        > "$work/summary"
      # The K per topology (the codebooks lines of info), for the chosen row.
      [ "$k" = chosen ] && k="chosen: $("$mocapz" info "$work/a.mcz.h5" | sed -n 's/^  [0-9]*: \([0-9]*\) cluster(s).*/\1/p' | paste -sd/ -)"
      # The summary row: | motions | failed | hours | input MB | bytes | ratio | KB/s | RMS | p99 | max | ...
      read -r motions hours bytes ratio mx < <(awk -F'|' '/^\| [0-9]/ {print $2, $4, $6, $7, $11}' "$work/summary")
      read -r codebooks streams < <("$mocapz" info "$work/a.mcz.h5" |
        sed -n 's/.*codebooks \([0-9]*\) + motion streams \([0-9]*\).*/\1 \2/p')
      seconds=$("$mocapz" info "$work/a.mcz.h5" | sed -n 's/.*, \([0-9.]*\) s of motion.*/\1/p')
      per_s=$(python3 -c "import sys; print(round(int(sys.argv[1]) / float(sys.argv[2])))" "$bytes" "$seconds")
      echo "| $subset | $motions | $hours | $k | $bytes | $codebooks | $streams | $per_s | $ratio | $mx |"
    done
  done
} | tee bench/results/scaling.md
