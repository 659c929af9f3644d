#!/usr/bin/env bash
# Regenerates the committed seed corpora tests/fuzz/corpus/{asf,amc,bvh,config,archive,stream}
# from the fixtures and small excerpts of the shared CMU data (../shared/data), and
# tests/fuzz/seed_archive.mcz.h5 (the archive fuzz_archive mutates and fuzz_stream takes its
# codebooks from) with mocapz (MOCAPZ_BIN, default build/src/mocapz; without it the committed
# seed archive is kept). Run from anywhere:
#   bash tests/fuzz/make_corpus.sh [path/to/shared/data]
# The seeds are small on purpose (< 300 KB in all); what libFuzzer grows from them is never
# committed (scripts/fuzz.sh fuzzes a temporary copy).
set -euo pipefail
shopt -s nullglob
umask 022
cp() { command cp --no-preserve=mode "$@"; }  # the shared data is read-only
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
data="${1:-$repo/../shared/data}"
fx="$repo/tests/fixtures"
out="$here/corpus"
rm -rf "$out"
mkdir -p "$out/asf" "$out/amc" "$out/bvh" "$out/config" "$out/archive" "$out/stream"

# ---- ASF: the fixtures, two whole CMU skeletons, a truncated one, a few malformed ones.
for f in micro mini_lf mini_rad extras; do cp "$fx/asf_amc/$f.asf" "$out/asf/$f.asf"; done
cp "$fx/asf_amc/mini.asf" "$out/asf/mini_crlf.asf"
cp "$data/cmu/05/05.asf" "$out/asf/cmu_05.asf"
cp "$data/cmu/135/135.asf" "$out/asf/cmu_135.asf"
head -n 60 "$data/cmu/01/01.asf" > "$out/asf/cmu_01_first60_truncated.asf"
for f in asf_cycle asf_limits_count asf_limits_unclosed asf_two_parents asf_unattached \
         asf_zero_direction asf_crlf_truncated asf_duplicate_bone asf_root_length_dof; do
  cp "$fx/asf_amc/bad/$f.asf" "$out/asf/bad_$f.asf"
done

# ---- AMC: byte 0 picks the fuzzer's skeleton (even: degrees, odd: `angle rad`), the rest
# is AMC text against it (bones root lhipjoint lfemur ltibia lfoot lowerback).
seed() { local sel="$1" name="$2"; shift 2; { printf "$sel"; cat "$@"; } > "$out/amc/$name"; }
seed '\x00' mini_lf.amc "$fx/asf_amc/mini_lf.amc"
seed '\x00' mini_crlf.amc "$fx/asf_amc/mini.amc"
seed '\x01' mini_rad.amc "$fx/asf_amc/mini_rad.amc"
seed '\x01' mini_degrees_on_rad_skeleton.amc "$fx/asf_amc/mini_lf.amc"
# Real CMU frames restricted to the fuzzer's bones: the header and frames 1-6 (cut at a
# frame boundary), from three subjects.
excerpt() {  # file frames
  awk -v last="$2" '
    /^[0-9]+[ \t\r]*$/ { frame = $1 + 0; if (frame > last) exit; print; next }
    frame == 0 { print; next }
    $1 == "root" || $1 == "lfemur" || $1 == "ltibia" || $1 == "lfoot" || $1 == "lowerback" { print }
  ' "$1"
}
for clip in 01/01_01 07/07_01 55/55_02; do
  name="cmu_$(basename "$clip")_first6.amc"
  { printf '\x00'; excerpt "$data/cmu/$clip.amc" 6; } > "$out/amc/$name"
done
# Malformed AMC, each one defect applied to mini_lf.amc (the fixtures in bad/ are written
# against micro.asf, which lacks two of the fuzzer's bones).
mini="$fx/asf_amc/mini_lf.amc"
bad() { local name="$1" prog="$2"; { printf '\x00'; awk "$prog" "$mini"; } > "$out/amc/bad_$name.amc"; }
bad bone_twice        '{ print } /^lfemur/ && !done { print; done = 1 }'
bad missing_bone      '/^lfoot/ && !done { done = 1; next } { print }'
bad unknown_bone      '/^ltibia/ && !done { sub(/^ltibia/, "ltibiax"); done = 1 } { print }'
bad inf_value         '/^ltibia/ && !done { $2 = "inf"; done = 1 } { print }'
bad too_few_values    '/^lfoot/ && !done { $3 = ""; done = 1 } { print }'
bad too_many_values   '/^lfoot/ && !done { $0 = $0 " 1.5"; done = 1 } { print }'
bad frame_sequence    '/^2$/ { $0 = "3" } { print }'
bad no_frame_number   '/^1$/ { next } { print }'
bad degrees_radians   '{ print } /^:DEGREES/ { print ":RADIANS" }'
bad frame_trailing    '/^2$/ { $0 = "2 x" } { print }'
{ printf '\x00'; head -c 400 "$mini"; } > "$out/amc/bad_truncated_mid_line.amc"
{ printf '\x01'; head -c 500 "$fx/asf_amc/mini.amc"; } > "$out/amc/bad_truncated_crlf.amc"
cp "$fx/asf_amc/bad/amc_empty.amc" "$out/amc/bad_empty.amc"

# ---- BVH: the fixtures, the hierarchy and first 3 frames of real CMU BVH files
# (`Frames: 3`), a few malformed ones.
for f in tiny tiny_crlf unusual cmu_02_01_first3; do cp "$fx/bvh/$f.bvh" "$out/bvh/$f.bvh"; done
first3() {  # file
  awk '
    { sub(/\r$/, "") }  # written with LF line ends (the CRLF variant is tiny_crlf.bvh)
    motion == 0 { print; if ($1 == "MOTION") motion = 1; next }
    /^Frames:/ { print "Frames: 3"; next }
    /^Frame Time:/ { print; n = 0; next }
    { if (n < 3) print; n++ }
  ' "$1"
}
for clip in 05/05_01 07/07_01; do
  [ -f "$data/cmu-bvh/$clip.bvh" ] || continue
  first3 "$data/cmu-bvh/$clip.bvh" > "$out/bvh/cmu_$(basename "$clip")_first3.bvh"
done
for f in channels_duplicate end_site_with_child extra_brace_close frames_truncated_blank \
         missing_brace_close offset_four_numbers value_count_short_crlf two_roots \
         frame_time_zero binary_garbage; do
  cp "$fx/bvh/bad/$f.bvh" "$out/bvh/bad_$f.bvh"
done

# ---- config: byte 0 picks the mode (even: the rest is a JSON config file; odd: --set
# arguments, one per line).
for f in "$repo"/configs/*.json; do { printf '\x00'; cat "$f"; } > "$out/config/file_$(basename "$f")"; done
c="$out/config"
printf '\x00{"tolerance_cm": 0.5, "clusters": 8, "seed": 18446744073709551615, "amc_fps": 60}' > "$c/file_mixed.json"
printf '\x00{"clip_frames": 12.0}' > "$c/bad_file_float_for_int.json"
printf '\x00{"tolerance_cm": "one"}' > "$c/bad_file_string_value.json"
printf '\x00{"bogus": 1}' > "$c/bad_file_unknown_key.json"
printf '\x00{"clip_frames": 2}' > "$c/bad_file_out_of_range.json"
printf '\x00[1, 2]' > "$c/bad_file_not_object.json"
printf '\x00{"tolerance_cm": 1e-3, "mean_step_cm": -0.0, "_x": [1]}' > "$c/bad_file_negative_zero.json"
printf '\x01tolerance_cm=2\nclip_frames=8' > "$c/set_quick.txt"
printf '\x01clusters=65535\nseed=0\nbezier=0\nfixed_components=3\nfixups=0\namc_fps=30\nbvh_cm_per_unit=2.54' > "$c/set_many.txt"
printf '\x01clip_frames=2' > "$c/bad_set_out_of_range.txt"
printf '\x01bogus=1' > "$c/bad_set_unknown.txt"
printf '\x01tolerance_cm=nan' > "$c/bad_set_nan.txt"
printf '\x01tolerance_cm' > "$c/bad_set_no_equals.txt"

# ---- the seed archive: two short motions, one per format and codebook, small skeletons
# (micro.asf with 23 frames of CMU 07_01; tiny.bvh with 23 frames of CMU 02_01's first three
# joints), 8-frame clips, two clusters (one without components), a 0.3 cm tolerance so that
# both have fix-ups. Small on purpose: fuzz_archive decodes every motion of every input.
mocapz="${MOCAPZ_BIN:-$repo/build/src/mocapz}"
if [ -x "$mocapz" ] && [ -f "$data/cmu/07/07_01.amc" ] && [ -f "$data/cmu-bvh/02/02_01.bvh" ]; then
  work="$(mktemp -d)"
  mkdir -p "$work/amc" "$work/bvh"
  cp "$fx/asf_amc/micro.asf" "$work/amc/07.asf"
  awk -v last=23 '
    /^[0-9]+[ \t\r]*$/ { frame = $1 + 0; if (frame > last) exit; print; next }
    frame == 0 { print; next }
    $1 == "root" || $1 == "lfemur" || $1 == "ltibia" { print }
  ' "$data/cmu/07/07_01.amc" > "$work/amc/07_01.amc"
  { sed -n '/HIERARCHY/,/^MOTION/p' "$fx/bvh/tiny.bvh"; echo "Frames: 23"; echo "Frame Time: 0.00833333"
    awk '/^Frame Time/ { m = 1; next } m && n < 23 { n++; for (i = 1; i <= 12; i++) printf "%s%s", $i, (i < 12 ? " " : "\n") }' \
      "$data/cmu-bvh/02/02_01.bvh"; } > "$work/bvh/02_01.bvh"
  (cd "$work" && "$mocapz" compress amc bvh -o "$here/seed_archive.mcz.h5" --threads 1 \
     --set tolerance_cm=0.3 --set clusters=2 --set clip_frames=8 >/dev/null)
  rm -rf "$work"
else
  echo "make_corpus.sh: no $mocapz (or no CMU 07_01/02_01): keeping the committed seed_archive.mcz.h5" >&2
fi

# ---- archive: lists of mutations of the seed archive (tests/fuzz/fuzz_archive.cpp: opcode,
# object, parameters; datasets in name order, 0 = codebooks/0/basis_q ... 25 =
# skeletons/text_offset), one of each kind.
a="$out/archive"
printf '\x00\x13\x05\x00\x04abcd' > "$a/overwrite_stream.bin"
printf '\x00\x18\x10\x00\x03{{{' > "$a/overwrite_skeleton_text.bin"
printf '\x01\x0e\x00\x00\x00' > "$a/element_frames_plus_one.bin"
printf '\x01\x14\x01\x80\x01' > "$a/element_stream_offset_last_minus_one.bin"
printf '\x01\x01\x00\x00\x05\x02' > "$a/element_components.bin"
printf '\x02\x14\x01\x00\x00\x00\x00' > "$a/resize_stream_offset_longer.bin"
printf '\x02\x02\x00\x00\x00\x00\x00' > "$a/resize_mean_q_shorter.bin"
printf '\x03\x06' > "$a/delete_codebook_1.bin"
printf '\x03\x0a' > "$a/delete_manifest.bin"
printf '\x04\x0d\x05' > "$a/retype_fps_float.bin"
printf '\x04\x10\x09' > "$a/retype_names_variable_strings.bin"
printf '\x05\x06\x00\x00\x00\x00\x10\x00\x00\x02' > "$a/splice_manifest.bin"
printf '\x05\x0f\x01\x00\x30\x00\x05\x01\x04,999' > "$a/splice_layout.bin"
printf '\x06\x00\x04\x00\x00\x00\x02' > "$a/attribute_format_version.bin"
printf '\x06\x02\x02\x00\x00\x00\x00' > "$a/attribute_codebook_clip_frames.bin"
printf '\x06\x00\x05\x03\x10\x00\x02\x01x' > "$a/attribute_settings_splice.bin"
printf '\x07\x00\x00\x04' > "$a/setting_clip_frames.bin"
printf '\x07\x0c\x00\x00' > "$a/setting_bezier_zero.bin"
printf '\x08\x01\x01\x02' > "$a/swap_codebooks.bin"
printf '\x08\x00\x0e\x0b' > "$a/swap_frames_first_frame.bin"

# ---- stream: byte 0 = motion of the seed archive (bit 7: its own frame count, else bytes
# 1-2 give it), then that motion's stream bytes: each seed motion as it is, claimed for
# twice and for 2 frames, and cut in half. Needs h5py (python3-h5py).
if /usr/bin/python3 -c 'import h5py' 2>/dev/null; then
  /usr/bin/python3 - "$here/seed_archive.mcz.h5" "$out/stream" <<'PY'
import sys, h5py
f = h5py.File(sys.argv[1], "r")
m = f["motions"]
off = m["stream_offset"][:].astype(int)
stream = m["stream"][:].tobytes()
for i, (name, frames) in enumerate(zip(m["name"][:], m["frames"][:])):
    name, b = name.decode(), stream[off[i]:off[i + 1]]
    open(f"{sys.argv[2]}/{name}.bin", "wb").write(bytes([0x80 | i]) + b)
    for n in (int(frames) * 2, 2):
        open(f"{sys.argv[2]}/{name}_frames{n}.bin", "wb").write(bytes([i, (n - 1) & 0xFF, (n - 1) >> 8]) + b)
    open(f"{sys.argv[2]}/{name}_truncated.bin", "wb").write(bytes([0x80 | i]) + b[:len(b) // 2])
PY
else
  echo "make_corpus.sh: no h5py: tests/fuzz/corpus/stream left empty" >&2
fi

du -sh --apparent-size "$out"/* "$out"
