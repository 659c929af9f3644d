#!/usr/bin/env bash
# The MPI job (docs/PIPELINE.md "Across machines"): `mpirun -np N mocapz compress` writes the
# same archive bytes as one process at N = 1, 2, 3 (on 2 cores: --oversubscribe), bounded or
# not; a process that fails or is killed ends the job with no archive left behind.
#   mpi_test.sh MOCAPZ SHARED_DATA FIXTURES WORK
set -u
mocapz=$1 data=$2 fixtures=$3 work=$4
rm -rf "$work"; mkdir -p "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # CI runs as root
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl_vader_single_copy_mechanism=none  # containers
source "$(dirname "$0")/checks.sh"
same() {  # same NAME A B: the two files are the same bytes
  if cmp "$2" "$3"; then ok; else bad "$1: $2 and $3 differ"; fi
}
nothing_left() {  # nothing_left NAME: no archive and no temporary file in $work/out_dir
  if [ -z "$(ls -A "$work/out_dir")" ]; then ok; else bad "$1: left behind: $(ls -A "$work/out_dir")"; fi
}

# Inputs: fixtures of other layouts, among them files that fail (unusual.bvh and bvh/bad/:
# reported and listed, the same in every process), and part of the shared CMU data (ASF and
# BVH topologies); the whole shared data once, below.
inputs=("$fixtures/bvh" "$fixtures/asf_amc/mini.amc")
[ -d "$data/cmu" ] && inputs+=("$data/cmu/07" "$data/cmu/135/135_06.amc" "$data/cmu-bvh/02")
check "one process (no MPI)" 4 "$mocapz" compress "${inputs[@]}" -o "$work/serial.h5" -q
check "one process, memory bound" 4 "$mocapz" compress "${inputs[@]}" -o "$work/bounded.h5" -q --set memory_mb=64
for n in 1 2 3; do
  check "mpirun -np $n" 4 mpirun -np "$n" "$mocapz" compress "${inputs[@]}" -o "$work/np$n.h5" -q
  contains "mpirun -np $n: the failed input named" "unusual.bvh"
  same "mpirun -np $n: the serial archive's bytes" "$work/serial.h5" "$work/np$n.h5"
done
check "mpirun -np 2, memory bound" 4 mpirun -np 2 "$mocapz" compress "${inputs[@]}" -o "$work/np2b.h5" -q --set memory_mb=64
same "mpirun -np 2, memory bound: the bounded serial archive's bytes" "$work/bounded.h5" "$work/np2b.h5"
check "mpirun -np 3, one thread each" 4 mpirun -np 3 "$mocapz" compress "${inputs[@]}" -o "$work/np3t.h5" -q --threads 1
same "mpirun -np 3, one thread each: the serial archive's bytes" "$work/serial.h5" "$work/np3t.h5"
check "the MPI archive verifies" 0 "$mocapz" verify "$work/np3.h5"
if [ -d "$data/cmu" ]; then
  check "all shared data, one process" 0 "$mocapz" compress "$data" -o "$work/all1.h5" -q
  check "all shared data, mpirun -np 2" 0 mpirun -np 2 "$mocapz" compress "$data" -o "$work/all2.h5" -q
  same "all shared data: the serial archive's bytes" "$work/all1.h5" "$work/all2.h5"
fi

mkdir -p "$work/out_dir"
# Processes that see different inputs (no shared file system): refused, named, no archive.
check "processes reading different inputs" 3 mpirun -np 1 "$mocapz" compress "$fixtures/bvh/tiny.bvh" -o "$work/out_dir/a.h5" \
  : -np 1 "$mocapz" compress "$fixtures/bvh/tiny_crlf.bvh" -o "$work/out_dir/a.h5"
contains "different inputs named" "process 1 of 2"
contains "different inputs explained" "every process must see the same files"
nothing_left "different inputs"

# A bad setting: every process finds it; one exit code.
check "a bad setting" 2 mpirun -np 2 "$mocapz" compress "${inputs[@]}" -o "$work/out_dir/a.h5" --set clusters=0
nothing_left "a bad setting"
# The writer's output folder missing: found before any work.
check "no output folder" 5 mpirun -np 2 "$mocapz" compress "${inputs[@]}" -o "$work/missing/a.h5"
contains "no output folder named" "missing"

# A process killed mid-job: mpirun names it; the job ends, no archive, no temporary file.
if [ -d "$data/cmu" ]; then
  mpirun -np 3 "$mocapz" compress "$data" -o "$work/out_dir/k.h5" -q >"$work/out" 2>&1 &
  job=$!
  victim=""
  for _ in $(seq 100); do  # the process of rank 2, once it runs
    for pid in $(pgrep -f "mocapz compress.*out_dir/k.h5" || true); do
      if tr '\0' '\n' <"/proc/$pid/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=2"; then victim=$pid; fi
    done
    [ -n "$victim" ] && break
    sleep 0.05
  done
  sleep 0.5
  [ -n "$victim" ] && kill -9 "$victim"
  wait "$job"; got=$?
  if [ -n "$victim" ] && [ "$got" != 0 ]; then ok; else bad "a killed process: exit $got (victim '$victim')"; fi
  contains "a killed process named" "rank 2"
  nothing_left "a killed process"
fi

echo "mpi_test: $passed passed, $failed failed"
[ "$failed" = 0 ]
