#!/usr/bin/env bash
# `mocapz view` end to end in headless Chromium (tests/viewer/viewer_test.mjs): the bundled
# sample compressed, an ASF and a BVH motion written as pages (with their originals, and one
# without), each opened, stepped to a frame, screenshotted, and its FK checked against
# `mocapz extract -o x.csv`.
#   viewer_test.sh MOCAPZ SAMPLE_DIR WORK_DIR NODE_MODULES
set -euo pipefail
mocapz=$1 sample=$2 work=$3 modules=$4
here=$(cd "$(dirname "$0")" && pwd)
chromium=${CHROMIUM:-/usr/bin/chromium}
if [ ! -x "$chromium" ]; then echo "SKIPPED: no chromium ($chromium; apt-get install chromium)"; exit 0; fi
rm -rf "$work" && mkdir -p "$work"
"$mocapz" compress "$sample" -o "$work/sample.mcz.h5" >/dev/null
check() {  # NAME ORIGINAL-OR-- FRAME
  local name=$1 original=$2 frame=$3 tag
  tag=$(basename "$name")$([ "$original" = "-" ] && echo _alone || true)
  if [ "$original" = "-" ]; then
    "$mocapz" view "$work/sample.mcz.h5" --motion "$name" --no-original -o "$work/$tag.html"
  else
    "$mocapz" view "$work/sample.mcz.h5" --motion "$name" --against "$original" -o "$work/$tag.html"
  fi
  "$mocapz" extract "$work/sample.mcz.h5" --motion "$name" -o "$work/$tag.csv"
  NODE_PATH="$modules" node "$here/viewer_test.mjs" "$work/$tag.html" "$work/$tag.csv" "$frame" "$work/$tag.png"
}
check cmu/07/07_05 "$sample/cmu/07/07_05.amc" 200
check cmu-bvh/02/02_01 "$sample/cmu-bvh/02/02_01.bvh" 120
check cmu/09/09_06 - 70
# A page is one file that needs nothing else: no address to fetch anything from.
if grep -Eo '(src|href)="https?://[^"]*"' "$work"/*.html; then echo "FAILED: a page refers to the network"; exit 1; fi
echo "viewer_test.sh: ok"
