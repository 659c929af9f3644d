#!/usr/bin/env bash
# Archives from others (docs/SECURITY.md), as a user meets them: archives crafted with h5py
# whose motion names would leave the output folder, and output folders with planted
# symbolic links. Each case is refused (exit 6 naming the motion and the rule, or exit 5 for
# a link) or written inside the folder, and the whole file tree around the output folder is
# compared before and after: nothing may change outside it.
#   untrusted_archive_test.sh MOCAPZ FIXTURES WORK
# Skips (prints "SKIPPED: no h5py") when /usr/bin/python3 has no h5py.
set -u
mocapz=$(realpath "$1") fixtures=$(realpath "$2") work=$3
python=/usr/bin/python3
if ! "$python" -c "import h5py" 2>/dev/null; then echo "SKIPPED: no h5py for $python"; exit 0; fi
rm -rf "$work"; mkdir -p "$work"
base=$fixtures/archive/format1_two_motions.mcz.h5   # motions 02_01 (BVH) and 07_01 (AMC)
source "$(dirname "$0")/checks.sh"

# craft OUT NAME...: the base archive with /motions/name replaced (names as Python bytes
# literals), as an editor with h5py would do it (HDF5 recomputes the checksums).
craft() {
  local out=$1; shift
  cp "$base" "$out"
  "$python" - "$out" "$@" <<'PY'
import sys, h5py, numpy as np
path, names = sys.argv[1], [eval(n) for n in sys.argv[2:]]
with h5py.File(path, "r+") as f:
    m = f["motions"]
    del m["name"]
    size = max(1, max(len(n) for n in names))
    # The type mocapz writes: fixed length, NUL-padded, UTF-8 (HDF5 will not convert h5py's
    # default ASCII strings to it), filled with the raw bytes.
    tid = h5py.h5t.C_S1.copy(); tid.set_size(size); tid.set_strpad(h5py.h5t.STR_NULLPAD); tid.set_cset(h5py.h5t.CSET_UTF8)
    dcpl = h5py.h5p.create(h5py.h5p.DATASET_CREATE)
    dcpl.set_chunk((len(names),)); dcpl.set_deflate(6); dcpl.set_fletcher32()
    ds = h5py.h5d.create(m.id, b"name", tid, h5py.h5s.create_simple((len(names),)), dcpl=dcpl)
    ds.write(h5py.h5s.ALL, h5py.h5s.ALL, np.array(names, dtype="S%d" % size), mtype=tid)
PY
}

# The tree around the output folder: every path, its type, size and content hash.
tree=$work/tree
snapshot() {
  (cd "$tree" && find . -mindepth 1 -printf '%p %y %l\n' | sort &&
     find . -type f -exec sha256sum {} + | sort -k2) > "$1"
}
reset_tree() {
  rm -rf "$tree"; mkdir -p "$tree/out/sub" "$tree/sibling"
  echo "precious" > "$tree/victim.bvh"
  echo "precious" > "$tree/sibling/victim.asf"
  echo "precious" > "$tree/x.bvh"
  echo "precious" > "$tree/out/x.bvh"
}
# outside_unchanged NAME: nothing outside out/sub differs from the snapshot taken before.
outside_unchanged() {
  snapshot "$work/after"
  if diff <(grep -v '^\./out/sub/\|  \./out/sub/' "$work/before") <(grep -v '^\./out/sub/\|  \./out/sub/' "$work/after") >"$work/diff"; then
    ok; else bad "$1: changed outside the output folder: $(cat "$work/diff")"; fi
}
# tree_unchanged NAME: nothing at all was written.
tree_unchanged() {
  snapshot "$work/after"
  if diff "$work/before" "$work/after" >"$work/diff"; then ok; else bad "$1: files written: $(cat "$work/diff")"; fi
}

# --- 1. Names that leave the folder: the archive is corrupt, nothing is written.
n=0
while IFS='|' read -r label name rule; do
  n=$((n + 1))
  craft "$work/bad$n.h5" "b'02_01'" "$name"
  reset_tree; snapshot "$work/before"
  check "$label: extract --all" 6 "$mocapz" extract "$work/bad$n.h5" --all -o "$tree/out/sub/"
  contains "$label: names the motion" "/motions/name[1]"
  contains "$label: names the rule" "$rule"
  tree_unchanged "$label: extract --all"
  check "$label: extract --motion" 6 "$mocapz" extract "$work/bad$n.h5" --motion 02_01 -o "$tree/out/sub/"
  tree_unchanged "$label: extract --motion"
  check "$label: info" 6 "$mocapz" info "$work/bad$n.h5"
  contains "$label: info names the rule" "not a safe motion name"
  check "$label: verify" 6 "$mocapz" verify "$work/bad$n.h5"
done <<'CASES'
../x|b'../x'|a '..' component
a/../../x|b'a/../../x'|a '..' component
../../..|b'../../..'|a '..' component
/abs/x|b'/abs/x'|an absolute path
a\..\x|b'a\\..\\x'|a backslash
C:x|b'C:x'|a drive letter ('C:')
NUL|b'x\x00/../../victim'|a NUL byte
newline|b'x\n../y'|a control byte (\x0a)
64 KB name|b'a' * 65536|longer than 4096 bytes (65536)
empty component|b'a//x'|an empty component
CASES
# The message shows a control byte escaped, never raw (no terminal rewriting).
craft "$work/esc.h5" "b'02_01'" "b'a\x1b[2Jb'"
check "escape byte" 6 "$mocapz" info "$work/esc.h5"
contains "escape byte shown escaped" 'a\x1b[2Jb'
if grep -q $'\x1b' "$work/out"; then bad "raw escape byte printed"; else ok; fi

# --- 2. Names that stay inside are written inside, sub-folders created; bytes >= 0x80 kept.
craft "$work/good.h5" "b'deep/er/02_01'" "b'caf\xe9/07_01'"
reset_tree; snapshot "$work/before"
check "nested names extract" 0 "$mocapz" extract "$work/good.h5" --all -o "$tree/out/sub/"
if [ -f "$tree/out/sub/deep/er/02_01.bvh" ] && [ -f "$tree/out/sub/caf"$'\xe9'"/07_01.amc" ] &&
   [ -f "$tree/out/sub/caf"$'\xe9'"/07_01.asf" ]; then ok; else bad "nested names not where they say: $(cd "$tree" && find .)"; fi
outside_unchanged "nested names"

# --- 3. Symbolic links planted in the output folder are not followed out of it.
reset_tree
ln -s ../../sibling "$tree/out/sub/deep"                       # a sub-folder that is a link
snapshot "$work/before"
check "planted folder link" 5 "$mocapz" extract "$work/good.h5" --all -o "$tree/out/sub/"
contains "planted folder link named" "deep is a symbolic link or not a folder"
outside_unchanged "planted folder link"
if [ -z "$(ls "$tree/sibling" | grep -v victim.asf)" ]; then ok; else bad "wrote into the link's target"; fi

reset_tree
ln -s ../../victim.bvh "$tree/out/sub/02_01.bvh"               # the file itself is a link
ln -s ../../sibling/new.amc "$tree/out/sub/07_01.amc"           # dangling: would create a file outside
snapshot "$work/before"
check "planted file link" 5 "$mocapz" extract "$base" --all -o "$tree/out/sub/"
contains "planted file link named" "02_01.bvh: it is a symbolic link"
outside_unchanged "planted file link"
check "planted dangling link" 5 "$mocapz" extract "$base" --motion 07_01 -o "$tree/out/sub/"
contains "dangling link named" "07_01.amc: it is a symbolic link"
outside_unchanged "planted dangling link"
if [ ! -e "$tree/sibling/new.amc" ]; then ok; else bad "dangling link created a file outside"; fi

# The ASF written beside an AMC, --frames, CSV: the same rules.
reset_tree
ln -s ../../sibling/victim.asf "$tree/out/sub/mine.asf"
ln -s ../../x.bvh "$tree/out/sub/part.csv"
snapshot "$work/before"
check "ASF beside AMC is a link" 5 "$mocapz" extract "$base" --motion 07_01 -o "$tree/out/sub/mine.amc"
contains "ASF link named" "mine.asf: it is a symbolic link"
check "CSV with --frames is a link" 5 "$mocapz" extract "$base" --motion 07_01 --frames 0:5 -o "$tree/out/sub/part.csv"
contains "CSV link named" "part.csv: it is a symbolic link"
check "--frames into the folder" 0 "$mocapz" extract "$base" --motion 02_01 --frames 0:5 -o "$tree/out/sub/"
outside_unchanged "ASF, CSV, --frames"
ln "$tree/victim.bvh" "$tree/out/sub/hard.bvh"                 # a hard link to a file outside
snapshot "$work/before"
check "hard link" 5 "$mocapz" extract "$base" --motion 02_01 -o "$tree/out/sub/hard.bvh"
contains "hard link named" "other hard links"
outside_unchanged "hard link"

# --- 4. compress: an input whose name cannot be stored is listed as failed, not stored.
in=$work/in; mkdir -p "$in"
cp "$fixtures/bvh/tiny.bvh" "$in/good.bvh"
cp "$fixtures/bvh/tiny.bvh" "$in/back\\slash.bvh"
cp "$fixtures/bvh/tiny.bvh" "$in/C:drive.bvh"
cp "$fixtures/bvh/tiny.bvh" "$in/new"$'\n'"line.bvh"
# A 400-joint chain, every joint turning: 1,203 markers, past the codec's 1,024.
{
  printf 'HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n'
  for i in $(seq 400); do printf 'JOINT j%d\n{\nOFFSET 0 0 1\nCHANNELS 3 Zrotation Xrotation Yrotation\n' "$i"; done
  for i in $(seq 401); do printf '}\n'; done
  printf 'MOTION\nFrames: 1\nFrame Time: 0.01\n'
  for i in $(seq 1206); do printf '0 '; done; printf '\n'
} > "$in/huge_skeleton.bvh"
check "compress bad names" 4 "$mocapz" compress "$in" -o "$work/names.mcz.h5" --set clip_frames=4
contains "huge skeleton refused" "huge_skeleton.bvh: its skeleton has 401 bones, 1203 markers: more than the 1024"
contains "backslash input listed" "cannot be stored: a backslash"
contains "drive input listed" "cannot be stored: a drive letter"
contains "newline input listed" "cannot be stored: a control byte (\x0a)"
check "compressed archive reads" 0 "$mocapz" info "$work/names.mcz.h5"
contains "good input stored" "good"
# Clashing names are qualified by their path, without a root or leading '..'.
mkdir -p "$work/c1" "$work/c2"
cp "$fixtures/bvh/tiny.bvh" "$work/c1/same.bvh"; cp "$fixtures/bvh/tiny.bvh" "$work/c2/same.bvh"
check "compress clashing names" 0 bash -c "cd '$work/c1' && '$mocapz' compress ../c1/same.bvh ../c2/same.bvh -o ../clash.mcz.h5 --set clip_frames=4"
check "clash archive extracts" 0 "$mocapz" info "$work/clash.mcz.h5"
contains "clash names inside" "c2/same"

# --- 5. --max-memory: refused with a message before allocating.
check "info under a tiny memory limit" 6 "$mocapz" info "$base" --max-memory 1KB
contains "memory limit named" "--max-memory"
check "extract under a small memory limit" 6 "$mocapz" extract "$base" --motion 07_01 -o "$work/m.amc" --max-memory 16KB
contains "decode limit named" "memory limit"
check "verify under a small memory limit" 6 "$mocapz" verify "$base" --max-memory 16KB
check "extract within the limit" 0 "$mocapz" extract "$base" --motion 07_01 -o "$work/m.amc" --max-memory 64MB
check "bad --max-memory" 2 "$mocapz" info "$base" --max-memory lots

# --- 6. --version names the libraries as linked.
check "version" 0 "$mocapz" --version
contains "version HDF5" "HDF5 1."
contains "version oneTBB" "oneTBB "
contains "version OpenBLAS" "OpenBLAS "

echo "untrusted archives: $passed passed, $failed failed"
[ "$failed" = 0 ]
