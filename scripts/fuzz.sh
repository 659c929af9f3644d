#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang + ASan + UBSan) and fuzzes each of them.
#   bash scripts/fuzz.sh [SECONDS] [TARGET...]   fuzz each target SECONDS (default 30)
#   bash scripts/fuzz.sh --runs N [TARGET...]    N executions per target instead
# TARGET is asf, amc, bvh (the readers), config (job settings), archive (the archive reader
# and what info/verify/extract do, on mutations of tests/fuzz/seed_archive.mcz.h5 held in
# memory), archive_hdf5 (the same mutations of real HDF5 files: slow) or stream (one
# motion's stream through the stream reader and the decoder); default: all seven, one
# after the other. archive and archive_hdf5 share one input grammar, so one corpus and one
# set of regressions (tests/fuzz/{corpus,regressions}/archive). First every file in tests/fuzz/regressions/<target>/ is run once through
# its target; then the target fuzzes a temporary copy of tests/fuzz/corpus/<target>/ (plus the
# passing regressions) with its dictionary if it has one, so the repository is never touched.
# Each target runs as one process on one core.
# Prints every target's execution count (libFuzzer's stat::number_of_executed_units) and
# exits non-zero when a target crashes, leaks, hangs, breaks a property or fails to build.
# Environment: CC/CXX (default clang/clang++), MOCAPZ_FUZZ_BUILD (default build-fuzz),
# MOCAPZ_FUZZ_BUILD_JOBS (default 2), MOCAPZ_FUZZ_FLAGS (extra libFuzzer flags, e.g.
# -max_total_time=1500 to cap a --runs run).
# Crash inputs are kept in $MOCAPZ_FUZZ_BUILD/artifacts/, full logs in $MOCAPZ_FUZZ_BUILD/logs/.
set -euo pipefail
cd "$(dirname "$0")/.."

usage() { sed -n '2,4p' "$0" >&2; exit 2; }
mode=time budget=30
if [ "${1:-}" = "--runs" ]; then
  [ $# -ge 2 ] || usage
  mode=runs budget=$2
  shift 2
elif [ $# -ge 1 ] && [[ "$1" =~ ^[0-9]+$ ]]; then
  budget=$1
  shift
fi
[[ "$budget" =~ ^[0-9]+$ ]] || usage
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(asf amc bvh config archive archive_hdf5 stream)
for t in "${targets[@]}"; do
  case "$t" in
    asf|amc|bvh|config|archive|archive_hdf5|stream) ;;
    *) echo "fuzz.sh: unknown target '$t' (asf, amc, bvh, config, archive, archive_hdf5 or stream)" >&2; exit 2 ;;
  esac
done

build="${MOCAPZ_FUZZ_BUILD:-build-fuzz}"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ ! -f "$build/CMakeCache.txt" ]; then
  CC="${CC:-clang}" CXX="${CXX:-clang++}" cmake -S tests/fuzz -B "$build" "${generator[@]}" >/dev/null
fi
# Quiet when it builds; the compiler's and linker's messages when it does not.
if ! cmake --build "$build" -j"${MOCAPZ_FUZZ_BUILD_JOBS:-2}" >"$build/build.log" 2>&1; then
  grep -E -B2 -A8 "error|FAILED" "$build/build.log" | head -80
  echo "fuzz.sh: the fuzz build failed (whole log: $build/build.log)" >&2
  exit 1
fi

mkdir -p "$build/artifacts" "$build/logs"
work="$(mktemp -d "${TMPDIR:-/tmp}/mocapz-fuzz.XXXXXX")"
trap 'rm -rf "$work"' EXIT
trap 'exit 130' INT TERM  # so that the EXIT trap cleans up then too
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# HDF5 1.10 leaks inside the library on some files it refuses (tests/lsan.supp, as for the
# sanitizer test run); only the archive and stream targets link it.
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/tests/lsan.supp:print_suppressions=0}"

# One line of libFuzzer's final stats, e.g. final_stat "$log" number_of_executed_units.
final_stat() { sed -n "s/^stat::$2: *//p" "$1" | tail -n 1; }

status=0
summary=()
for t in "${targets[@]}"; do
  bin="$build/fuzz_$t"
  log="$build/logs/fuzz_$t.log"
  result=ok
  inputs=$t  # the corpus and regressions folder
  [ "$t" = archive_hdf5 ] && inputs=archive

  # Regressions: every committed reproducer, run once.
  regressions=()
  for f in "tests/fuzz/regressions/$inputs"/*; do [ -f "$f" ] && regressions+=("$f"); done
  failed=0 passing=()
  for f in "${regressions[@]}"; do
    rlog="$build/logs/fuzz_${t}_regression_$(basename "$f").log"
    # -timeout=3: the slow_* inputs (100-160 KB) take seconds under ASan while a reader is
    # superlinear, milliseconds once it is linear; every other input takes milliseconds.
    if ! "$bin" -timeout=3 -rss_limit_mb=2048 "$f" >"$rlog" 2>&1; then
      echo "fuzz_$t: regression $f FAILS (log: $rlog):"
      grep -E "ERROR|SUMMARY|property violated|runtime error" "$rlog" | head -n 3 | sed 's/^/    /'
      failed=$((failed + 1))
    else
      passing+=("$f")
    fi
  done
  if [ ${#regressions[@]} -gt 0 ]; then
    echo "fuzz_$t: $(( ${#regressions[@]} - failed )) of ${#regressions[@]} regression input(s) pass"
    if [ "$failed" -gt 0 ]; then result="$failed REGRESSION(S) FAIL"; status=1; fi
  fi

  corpus="$work/$t"
  mkdir -p "$corpus"
  cp tests/fuzz/corpus/"$inputs"/* "$corpus"/
  # The passing regressions seed the run too (a failing one is reported above already),
  # except the big slow_* ones: libFuzzer's input size limit follows the largest seed.
  for f in "${passing[@]}"; do
    [ "$(wc -c <"$f")" -gt 16384 ] || cp "$f" "$corpus"/
  done
  if [ "$mode" = runs ]; then limit=(-runs="$budget"); else limit=(-max_total_time="$budget"); fi
  dict=()
  [ -f "tests/fuzz/$inputs.dict" ] && dict=(-dict="tests/fuzz/$inputs.dict")
  # fuzz_archive_hdf5: HDF5 allocates and frees big blocks for every file and dataset it opens;
  # with ASan's default 256 MB quarantine each is fresh memory (page faults): a smaller one
  # makes it about 1.4x faster (500 runs of the seed: 5.0 s, 3.7 s), use-after-free of a block freed more than 16 MB earlier aside.
  asan=${ASAN_OPTIONS:-}
  [ "$t" = archive_hdf5 ] && [ -z "$asan" ] && asan=quarantine_size_mb=16
  echo "fuzz_$t: fuzzing ($mode $budget) ..."
  # shellcheck disable=SC2086  # MOCAPZ_FUZZ_FLAGS is a list of flags
  if ! ASAN_OPTIONS="$asan" "$bin" "${limit[@]}" -print_final_stats=1 -timeout=10 -rss_limit_mb=2048 \
      "${dict[@]}" -artifact_prefix="$build/artifacts/fuzz_$t-" \
      ${MOCAPZ_FUZZ_FLAGS:-} "$corpus" >"$log" 2>&1; then
    echo "fuzz_$t: FAILED (log: $log):"
    grep -E "ERROR|SUMMARY|property violated|artifact|Test unit written" "$log" | tail -n 8
    result=FAILED
    status=1
  fi
  execs="$(final_stat "$log" number_of_executed_units)"
  rate="$(final_stat "$log" average_exec_per_sec)"
  echo "fuzz_$t: stat::number_of_executed_units: ${execs:-?} (${rate:-?} exec/s)"
  summary+=("$(printf '%-17s %14s executions %8s exec/s  %s' "fuzz_$t" "${execs:-?}" "${rate:-?}" "$result")")
done

echo "---- fuzz summary ($mode $budget per target, $(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores)"
printf '%s\n' "${summary[@]}"
exit "$status"
