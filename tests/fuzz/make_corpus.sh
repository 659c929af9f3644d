#!/usr/bin/env bash
# Regenerates the committed seed corpora tests/fuzz/corpus/{asf,amc,bvh} from the fixtures and
# small excerpts of the shared CMU data (../shared/data). Run from anywhere:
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
mkdir -p "$out/asf" "$out/amc" "$out/bvh"

# ---- ASF: the fixtures, two whole CMU skeletons, a truncated one, a few malformed ones.
for f in micro mini_lf mini_rad extras; do cp "$fx/asf_amc/$f.asf" "$out/asf/$f.asf"; done
cp "$fx/asf_amc/mini.asf" "$out/asf/mini_crlf.asf"
cp "$data/cmu/05/05.asf" "$out/asf/cmu_05.asf"
cp "$data/cmu/135/135.asf" "$out/asf/cmu_135.asf"
head -n 60 "$data/cmu/01/01.asf" > "$out/asf/cmu_01_first60_truncated.asf"
for f in asf_cycle asf_limits_count asf_limits_unclosed asf_two_parents asf_unattached \
         asf_zero_direction asf_crlf_truncated asf_duplicate_bone asf_length_dof; do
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

du -sh --apparent-size "$out"/* "$out"
