#!/usr/bin/env bash
# Builds mocapz and runs the whole test suite: this is README's test command.
#   bash scripts/test.sh             release build in build/, then ctest
#   bash scripts/test.sh --sanitize  the same under ASan + UBSan in build-asan/
#   bash scripts/test.sh --mpi       the MPI build (-DMOCAPZ_MPI=ON) in build-mpi/: its test only
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
if [ "${1:-}" = "--mpi" ]; then
  # The program is all its test needs (tests/mpi_test.sh: mpirun with 1, 2 and 3 processes).
  cmake -S . -B build-mpi -G Ninja -DMOCAPZ_WERROR=ON -DCMAKE_BUILD_TYPE=Release -DMOCAPZ_MPI=ON \
        -DMOCAPZ_BUILD_BENCH=OFF -DMOCAPZ_PYTHON=OFF >/dev/null
  cmake --build build-mpi -j"$jobs" --target mocapz
  ctest --test-dir build-mpi --output-on-failure -R '^mpi\.'
  exit
fi
if [ "${1:-}" = "--sanitize" ]; then
  build=build-asan
  # No benchmarks: this run never executes them (the release build keeps them compiling).
  # -O1 -g1 instead of RelWithDebInfo's -O2 -g: about half the compile time, and line tables
  # are all ASan's and UBSan's stack traces need (the sanitizer flags are CMakeLists.txt's).
  flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DMOCAPZ_SANITIZE=ON -DMOCAPZ_BUILD_BENCH=OFF
         "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG")
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export LSAN_OPTIONS=suppressions=$PWD/tests/lsan.supp:print_suppressions=0
else
  build=build
  flags=(-DCMAKE_BUILD_TYPE=Release)
fi
cmake -S . -B "$build" -G Ninja -DMOCAPZ_WERROR=ON "${flags[@]}" >/dev/null
cmake --build "$build" -j"$jobs"
ctest --test-dir "$build" --output-on-failure -j"$jobs"
