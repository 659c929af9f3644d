#!/usr/bin/env bash
# The CLI as a user meets it: output, messages and exit codes (see README "Exit codes").
#   cli_test.sh MOCAPZ SHARED_DATA FIXTURES WORK [REPEATS]
# REPEATS: compressions at 2 threads compared for determinism (24; fewer under the
# sanitizers, which make each run slow and do not look for races).
set -u
mocapz=$1 data=$2 fixtures=$3 work=$4 repeats=${5:-24}
rm -rf "$work"; mkdir -p "$work"
source "$(dirname "$0")/checks.sh"

if [ -d "$data/cmu" ]; then
  check "info on all shared data" 0 "$mocapz" info "$data"
  contains "info total" "total: 100 motions, 93028 frames"
  contains "info lists an AMC" "cmu/135/135_02"
  check "info json" 0 "$mocapz" info --json "$data/cmu/09"
  contains "info json frames" '"frames": 141'

  # A small database with broken files beside good ones.
  db=$work/db; mkdir -p "$db/09" "$db/orphan" "$db/bvh"
  cp "$data/cmu/09/09.asf" "$data/cmu/09/09_06.amc" "$db/09/"
  head -c 50000 "$data/cmu/09/09_06.amc" > "$db/09/09_99.amc"          # truncated mid-frame
  cp "$data/cmu/09/09_06.amc" "$db/orphan/77_01.amc"                   # no ASF anywhere
  : > "$db/bvh/empty.bvh"
  head -c 4096 /dev/urandom > "$db/bvh/noise.bvh"
  check "info partial failure" 4 "$mocapz" info "$db"
  contains "good file listed" "09/09_06"
  contains "truncated file named" "09_99.amc:"
  contains "orphan amc explained" "no skeleton for this AMC"
  contains "empty bvh named" "empty.bvh"
  contains "total counts errors" "total: 1 motions, 141 frames"

  check "convert amc->bvh" 0 "$mocapz" convert "$data/cmu/09/09_06.amc" -o "$work/09_06.bvh"
  check "info on converted bvh" 0 "$mocapz" info "$work/09_06.bvh"
  contains "converted bvh frames" " 141 "
  check "convert into a missing folder" 5 "$mocapz" convert "$work/09_06.bvh" -o "$work/back/09_06.amc"
  contains "output error named" "cannot write"
  mkdir -p "$work/back"
  check "convert bvh->amc" 0 "$mocapz" convert "$work/09_06.bvh" -o "$work/back/09_06.amc"
  check "info on converted amc" 0 "$mocapz" info "$work/back/09_06.amc"
  check "convert to csv" 0 "$mocapz" convert "$data/cmu/09/09_06.amc" -o "$work/09_06.csv"
  if [ "$(head -1 "$work/09_06.csv")" = "frame,joint,x,y,z" ]; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL csv header"; fi

  # --- The database job: compress, verify, extract, determinism, failures, interruption.
  sub=$work/sub; mkdir -p "$sub/cmu/07" "$sub/bvh/02"
  cp "$data/cmu/07/07.asf" "$data/cmu/07/07_01.amc" "$data/cmu/07/07_02.amc" "$data/cmu/07/07_09.amc" "$sub/cmu/07/"
  cp "$data/cmu-bvh/02/02_01.bvh" "$data/cmu-bvh/02/02_03.bvh" "$sub/bvh/02/"
  check "compress 1 thread" 0 "$mocapz" compress "$sub" -o "$work/a1.mcz.h5" --threads 1
  contains "summary table" "| 5 | 0 |"
  check "compress 2 threads" 0 "$mocapz" compress "$sub" -o "$work/a2.mcz.h5" --threads 2
  check "archives identical at 1 and 2 threads" 0 cmp "$work/a1.mcz.h5" "$work/a2.mcz.h5"
  # A BVH joint whose position channels change (a stretching bone): compressed and extracted
  # as BVH within the tolerance; as AMC it cannot be written (ASF translates only its root),
  # which is said (exit 2), not written centimetres off.
  mkdir -p "$work/stretch"; cp "$fixtures/bvh/stretching_abdomen.bvh" "$work/stretch/"
  check "compress a stretching bone" 0 "$mocapz" compress "$work/stretch" -o "$work/stretch.mcz.h5" --set clip_frames=4
  check "verify the stretching bone" 0 "$mocapz" verify "$work/stretch.mcz.h5" --against "$work/stretch"
  check "extract the stretching bone as bvh" 0 "$mocapz" extract "$work/stretch.mcz.h5" --motion stretching_abdomen -o "$work/stretch_out.bvh"
  check "extract the stretching bone as amc" 2 "$mocapz" extract "$work/stretch.mcz.h5" --motion stretching_abdomen -o "$work/stretch_out.amc"
  contains "why not as amc" "as AMC, joint abdomen would move by up to"
  check "convert the stretching bone to amc" 2 "$mocapz" convert "$fixtures/bvh/stretching_abdomen.bvh" -o "$work/stretch_c.amc"
  # The tolerance is a contract: a motion over it is named and compress exits 7, never 0
  # (fix-ups off leaves joints over 1 cm); with --strict nothing is written.
  check "over the tolerance is not success" 7 "$mocapz" compress "$sub" -o "$work/over.mcz.h5" --set fixups=0
  contains "motion over the tolerance named" "07_01: a joint is over the 1 cm tolerance"
  check "--strict writes nothing over the tolerance" 7 "$mocapz" compress "$sub" -o "$work/over_strict.mcz.h5" --set fixups=0 --strict
  contains "--strict says why" "over the tolerance and --strict was given; no archive written"
  if [ ! -e "$work/over_strict.mcz.h5" ]; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL --strict wrote an archive"; fi
  # A race shows up only now and then (OpenBLAS's serial build differed in 1 run of 10):
  # 24 more runs at 2 threads must all give the same bytes (catches a 1-in-10 race 92 % of the time).
  differing=0
  for run in $(seq "$repeats"); do
    "$mocapz" compress "$sub" -o "$work/a3.mcz.h5" --threads 2 >/dev/null 2>&1
    cmp -s "$work/a1.mcz.h5" "$work/a3.mcz.h5" || differing=$((differing + 1))
  done
  if [ "$differing" = 0 ]; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL $differing of $repeats runs at 2 threads differ"; fi
  check "verify against originals" 0 "$mocapz" verify "$work/a1.mcz.h5" --against "$sub"
  contains "verify clean" "verify: 5 motions, 0 problem(s)"
  check "info on archive" 0 "$mocapz" info "$work/a1.mcz.h5"
  contains "info archive motions" "motions 5, frames"
  check "info on archive json" 0 "$mocapz" info --json "$work/a1.mcz.h5"
  contains "info json sizes" '"motion_streams"'
  mkdir -p "$work/ex"
  check "extract amc" 0 "$mocapz" extract "$work/a1.mcz.h5" --motion 07_01 -o "$work/ex/07_01.amc"
  check "extracted amc re-reads" 0 "$mocapz" info "$work/ex/07_01.amc"
  contains "extracted frames" " 316 "
  if cmp -s "$work/ex/07_01.asf" "$sub/cmu/07/07.asf"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL extracted ASF is not the original"; fi
  check "extract at one thread" 0 "$mocapz" extract "$work/a1.mcz.h5" --motion 07_01 -o "$work/07_01_t1.amc" --threads 1
  if cmp -s "$work/07_01_t1.amc" "$work/ex/07_01.amc"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL extract --threads 1 differs"; fi
  # Over an existing file, longer and shorter than the motion: the same bytes as a new file.
  head -c 2000000 /dev/urandom > "$work/over.amc"; printf 'old' > "$work/under.amc"
  check "extract over a longer file" 0 "$mocapz" extract "$work/a1.mcz.h5" --motion 07_01 -o "$work/over.amc"
  check "extract over a shorter file" 0 "$mocapz" extract "$work/a1.mcz.h5" --motion 07_01 -o "$work/under.amc"
  check "over a longer file: the new file's bytes" 0 cmp "$work/over.amc" "$work/ex/07_01.amc"
  check "over a shorter file: the new file's bytes" 0 cmp "$work/under.amc" "$work/ex/07_01.amc"
  check "verify at one thread" 0 "$mocapz" verify "$work/a1.mcz.h5" --threads 1
  check "extract bvh of a bvh motion" 0 "$mocapz" extract "$work/a1.mcz.h5" --motion bvh/02/02_01 -o "$work/ex/02_01.bvh"
  check "extracted bvh re-reads" 0 "$mocapz" info "$work/ex/02_01.bvh"
  contains "extracted bvh frames" " 344 "
  # OpenBLAS is opened by the encoder alone (codec/openblas.hpp), TBB by the commands that
  # run TBB work (cli/tbb_on_demand.cpp): the loader's log of the files it maps names both
  # for compress, OpenBLAS never for a command that only decodes, TBB not for extract (its
  # runs on side threads) or info.
  check "compress with the loader's log" 0 env LD_DEBUG=files "$mocapz" compress "$sub/cmu/07" -o "$work/ld.mcz.h5"
  contains "compress opens OpenBLAS" "libopenblas"
  contains "compress opens TBB" "libtbb"
  for command in "extract $work/a1.mcz.h5 --motion bvh/02/02_01 -o $work/ld.bvh" "verify $work/a1.mcz.h5" "info $work/a1.mcz.h5"; do
    # shellcheck disable=SC2086  # the command's words
    check "${command%% *} with the loader's log" 0 env LD_DEBUG=files "$mocapz" $command
    if grep -q "libopenblas" "$work/out"; then bad "${command%% *} opened OpenBLAS"; else ok; fi
    case "$command" in
      verify*) ;;
      *) if grep -q "libtbb" "$work/out"; then bad "${command%% *} opened TBB"; else ok; fi ;;
    esac
  done
  check "extract frame range" 0 "$mocapz" extract "$work/a1.mcz.h5" --motion 07_02 --frames 10:30 -o "$work/ex/07_02.csv"
  if [ "$(wc -l < "$work/ex/07_02.csv")" = "$((20 * 31 + 1))" ]; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL --frames 10:30 rows"; fi
  check "extract all" 0 "$mocapz" extract "$work/a1.mcz.h5" --all -o "$work/ex"
  check "extract unknown motion" 2 "$mocapz" extract "$work/a1.mcz.h5" --motion nope -o "$work/ex/x.amc"
  contains "unknown motion named" "no motion named 'nope'"
  check "extract bad frames" 2 "$mocapz" extract "$work/a1.mcz.h5" --motion 07_01 --frames 300:900 -o "$work/ex/x.amc"

  # Broken files beside good ones: compressed anyway, each failure listed, exit "partial".
  cp "$db/09/09_99.amc" "$sub/cmu/07/07_99.amc"
  : > "$sub/bvh/02/empty.bvh"
  check "compress with broken files" 4 "$mocapz" compress "$sub" -o "$work/p.mcz.h5"
  contains "truncated listed" "07_99.amc:"
  contains "empty listed" "empty.bvh"
  check "partial archive verifies" 0 "$mocapz" verify "$work/p.mcz.h5"
  check "strict refuses" 3 "$mocapz" compress "$sub" -o "$work/strict.mcz.h5" --strict
  if [ ! -e "$work/strict.mcz.h5" ]; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL --strict wrote an archive"; fi
  rm -f "$sub/cmu/07/07_99.amc" "$sub/bvh/02/empty.bvh"

  # Settings errors name the key; a read-only place is an output error.
  # A memory bound: the clip vectors and encoded arrays in a scratch file, the same archive;
  # a bound below 64 MB or a scratch folder that cannot hold a file is refused, named.
  check "compress with a memory bound" 0 "$mocapz" compress "$sub" -o "$work/bounded.mcz.h5" --threads 2 --set memory_mb=64
  check "a memory bound leaves the archive the same" 0 cmp "$work/a2.mcz.h5" "$work/bounded.mcz.h5"
  check "memory bound too small" 2 "$mocapz" compress "$sub" -o "$work/x.mcz.h5" --set memory_mb=10
  contains "memory bound range named" "memory_mb = '10': expected 0 (no bound) or a whole number of MB"
  check "scratch folder missing" 5 env TMPDIR="$work/no-such-folder" "$mocapz" compress "$sub" -o "$work/x.mcz.h5" --set memory_mb=64
  contains "scratch folder named" "$work/no-such-folder"
  # Under mpirun, a build without MPI refuses instead of running the whole job in each process.
  if ! "$mocapz" --version | grep -q '^MPI'; then
    check "mpirun with a build without MPI" 2 env OMPI_COMM_WORLD_SIZE=2 "$mocapz" compress "$sub" -o "$work/x.mcz.h5"
    contains "mpirun without MPI explained" "built without MPI: build it with -DMOCAPZ_MPI=ON"
  fi
  check "unknown setting" 2 "$mocapz" compress "$sub" -o "$work/x.mcz.h5" --set bogus=1
  contains "unknown setting named" "unknown setting 'bogus'"
  check "out of range setting" 2 "$mocapz" compress "$sub" -o "$work/x.mcz.h5" --set clip_frames=2
  contains "range named" "clip_frames = 2: expected a value in [4, 64]"
  echo '{"tolerance_cm": "one"}' > "$work/bad.json"
  check "config wrong type" 2 "$mocapz" compress "$sub" -o "$work/x.mcz.h5" --config "$work/bad.json"
  contains "config key named" "key 'tolerance_cm': expected a number"
  check "config file quick" 0 "$mocapz" compress "$sub" -o "$work/q.mcz.h5" --config "$(dirname "$0")/../configs/quick.json"
  check "missing output folder" 5 "$mocapz" compress "$sub" -o "$work/no/such/dir/x.mcz.h5"

  # Corruption is reported, never decoded silently.
  # Into the motion streams' first chunk (HDF5 leaves unused, unread space between objects:
  # the file's middle byte need not be data).
  cp "$work/a1.mcz.h5" "$work/c.mcz.h5"
  at=$(/usr/bin/python3 -c 'import sys, h5py; print(h5py.File(sys.argv[1], "r")["motions/stream"].id.get_chunk_info(0).byte_offset)' "$work/c.mcz.h5")
  printf '\xff\xfe\xfd\xfc' | dd of="$work/c.mcz.h5" bs=1 seek=$((at + 100)) conv=notrunc status=none
  check "flipped bytes fail verify" 6 "$mocapz" verify "$work/c.mcz.h5"
  head -c $(($(stat -c %s "$work/a1.mcz.h5") / 2)) "$work/a1.mcz.h5" > "$work/t.mcz.h5"
  check "truncated archive" 6 "$mocapz" info "$work/t.mcz.h5"
  check "not an archive" 6 "$mocapz" verify "$sub/cmu/07/07.asf"

  # A sweep: parsed once, one row per point, CSV + JSON + SVG; identical sizes when rerun.
  here=$(cd "$(dirname "$0")/.." && pwd)
  check "sweep quick" 0 bash -c "cd '$here' && '$mocapz' sweep configs/sweep-quick.json -o '$work/sweep1'"
  contains "sweep reused parsing" "reused: the parsed inputs (3 motions"
  contains "sweep reused clip vectors" "clip vectors built 2 times for 3 points (reused by 1)"
  contains "sweep lossless baseline" "| gzip -9 | lossless |"
  check "sweep rerun" 0 bash -c "cd '$here' && '$mocapz' sweep configs/sweep-quick.json -o '$work/sweep2'"
  if [ "$(cut -d, -f1-5 "$work/sweep1/results.csv")" = "$(cut -d, -f1-5 "$work/sweep2/results.csv")" ] &&
     [ "$(wc -l < "$work/sweep1/results.csv")" = 6 ] && grep -q "<polyline" "$work/sweep1/rd.svg" &&
     grep -q "gzip -9 (lossless)" "$work/sweep1/rd.svg"; then
    passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL sweep results differ or are incomplete"; fi
  # Bad sweep configs: each exit 2 (a config error) with a message naming what is wrong.
  bad_sweep() {  # bad_sweep NAME JSON TEXT
    echo "$2" > "$work/badsweep.json"
    check "sweep $1" 2 "$mocapz" sweep "$work/badsweep.json" -o "$work/sweep3"
    contains "sweep $1: message" "$3"
  }
  bad_sweep "unknown key" '{"inputs": ["x"], "grid": {"tolerance": [1]}}' "unknown setting 'tolerance'"
  bad_sweep "lossless not a shell" '{"inputs": ["x"], "grid": {"tolerance_cm": [1]}, "lossless": ["rm -rf /"]}' \
    "is not one of gzip, xz, zstd, bzip2"
  bad_sweep "curve not a key" '{"inputs": ["x"], "series": [{"name": "a", "grid": {"clusters": [1]}, "curve": "k"}]}' \
    "curve 'k' is not one of its grid's keys"
  bad_sweep "number past double" '{"inputs": ["x"], "grid": {"tolerance_cm": [1e309]}}' "not valid JSON"
  bad_sweep "too many points" "{\"inputs\": [\"x\"], \"grid\": {\"clusters\": [$(seq -s, 1 1001)]}}" "more than 1000 points"

  # A full disk (a file-size limit): a clear output error, no archive, no temporary file.
  check "file size limit" 5 bash -c "ulimit -f 40; '$mocapz' compress '$sub' -o '$work/full.mcz.h5'"
  contains "write error named" "cannot write"
  if [ ! -e "$work/full.mcz.h5" ] && [ -z "$(ls -A "$work" | grep -F '.full.mcz.h5.tmp')" ]; then
    passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL file size limit left files: $(ls -a "$work" | grep full)"; fi

  # Interrupted: no archive under the name, no temporary file left. (0.5 s in: the whole job
  # takes 1.7 s on this machine in its fast phases, so 2 s could come after the end.)
  "$mocapz" compress "$data" -o "$work/k.mcz.h5" --threads 2 >/dev/null 2>&1 &
  pid=$!
  sleep 0.5
  kill -INT $pid
  wait $pid; code=$?
  if [ "$code" = 130 ] && [ ! -e "$work/k.mcz.h5" ] && [ -z "$(ls -A "$work" | grep -F '.k.mcz.h5.tmp')" ]; then
    passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL interrupt: exit $code, files: $(ls -a "$work" | grep k.mcz)"; fi
else
  echo "*** WARNING: $data missing: CLI tests on real data SKIPPED ***"
fi

# info names the archive's own format version, not the one this build writes.
check "info of a format-5 archive" 0 "$mocapz" info "$fixtures/archive/format5_no_components.mcz.h5"
contains "info says format 5" "mocapz archive, format_version 5"
check "missing input" 3 "$mocapz" info "$work/does-not-exist"
contains "missing input named" "does-not-exist: no such file or folder"
check "no subcommand" 2 "$mocapz"
check "unknown option" 2 "$mocapz" info --bogus x
check "bad output extension" 2 "$mocapz" convert "$work/x.bvh" -o "$work/x.txt"
contains "bad output explained" "expected a .amc, .bvh or .csv name"

echo "cli: $passed passed, $failed failed"
[ "$failed" = 0 ]
