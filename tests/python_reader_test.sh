#!/usr/bin/env bash
# tests/python_reader_test.sh ARCHIVE MOCAPZ_BINARY
#
# Checks scripts/mcz_read.py (the h5py-only reader of docs/FORMAT.md) against mocapz itself,
# for every motion of ARCHIVE:
#   - the stream decodes to ceil((frames-1)/(L-1)) clips and is read to its last byte;
#   - its fix-up count equals the manifest's motions[i].fixups;
#   - the root trajectory (marker 0 = the root's point, boundary frames averaged, plus the
#     root's translation fix-ups) matches the root joint of `mocapz extract --motion NAME
#     -o x.csv` to 0.01 cm (CSV has 4 decimals), well inside the archive's tolerance_cm.
#     Marker 0 alone is only reported: it may be more than tolerance_cm off wherever a root
#     fix-up corrects it (the codec guarantees the tolerance after fix-ups, not before).
# Skips (exit 0) when /usr/bin/python3 has no h5py. Last line: "N passed, M failed".
set -uo pipefail
if [ $# -ne 2 ]; then
  echo "usage: $0 ARCHIVE MOCAPZ_BINARY" >&2
  exit 2
fi
ARCHIVE=$1
MOCAPZ=$2
PYTHON=/usr/bin/python3
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if ! "$PYTHON" -c "import h5py, numpy" 2>/dev/null; then
  echo "SKIPPED: no h5py (apt-get install python3-h5py python3-numpy)"
  exit 0
fi
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

"$PYTHON" - "$ARCHIVE" "$MOCAPZ" "$HERE/../scripts" "$WORK" <<'EOF'
import csv, math, subprocess, sys
archive, mocapz, scripts, work = sys.argv[1:5]
sys.path.insert(0, scripts)
import numpy as np
import mcz_read

passed = failed = 0
try:
    f = mcz_read.open_archive(archive)
except Exception as e:
    print(f"FAIL open {archive}: {e}")
    print("0 passed, 1 failed")
    sys.exit(1)
tolerance = mcz_read.read_settings(f)["tolerance_cm"]
manifest = {m["name"]: m for m in mcz_read.read_manifest(f)["motions"]}
codebooks = {}
for row in mcz_read.list_motions(f):
    name, problems = row["name"], []
    try:
        cb = codebooks.setdefault(row["codebook"], mcz_read.read_codebook(f, row["codebook"]))
        m = mcz_read.read_motion(f, name, cb)
        want_clips = max(1, math.ceil((row["frames"] - 1) / (cb["clip_frames"] - 1)))
        if len(m["clusters"]) != want_clips:
            problems.append(f"{len(m['clusters'])} clips, expected {want_clips}")
        if m["stream_read"] != m["stream_bytes"]:
            problems.append(f"read {m['stream_read']} of {m['stream_bytes']} stream bytes")
        if len(m["fixups"]) != manifest[name]["fixups"]:
            problems.append(f"{len(m['fixups'])} fix-ups, manifest says {manifest[name]['fixups']}")
        csv_path = f"{work}/{row['index']}.csv"
        subprocess.run([mocapz, "extract", archive, "--motion", name, "-o", csv_path],
                       check=True, capture_output=True)
        roots = {}
        with open(csv_path) as handle:
            for r in csv.DictReader(handle):
                roots.setdefault(int(r["frame"]), (float(r["x"]), float(r["y"]), float(r["z"])))
        extracted = np.array([roots[i] for i in range(row["frames"])])
        marker = mcz_read.motion_markers(cb, m)[:, 0]
        raw = np.linalg.norm(marker - extracted, axis=1).max()
        fixed = np.linalg.norm(mcz_read.root_trajectory(f, cb, m) - extracted, axis=1).max()
        if not fixed <= min(0.01, tolerance):
            problems.append(f"root with fix-ups {fixed:.5f} cm from extract's root (marker 0 alone {raw:.4f} cm)")
    except Exception as e:
        problems.append(f"{type(e).__name__}: {e}")
    if problems:
        failed += 1
        print(f"FAIL {name}: " + "; ".join(problems))
    else:
        passed += 1
        print(f"ok   {name}: {len(m['clusters'])} clips, {len(m['fixups'])} fix-ups, "
              f"root within {fixed:.5f} cm "
              f"(marker 0 alone {raw:.3f} cm, tolerance {tolerance:g})")
if passed + failed < 1:
    failed += 1
    print("FAIL: the archive has no motions")
print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
EOF
