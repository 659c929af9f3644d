#!/usr/bin/env bash
# Builds mocapz and runs the whole test suite: this is README's test command.
#   bash scripts/test.sh             release build in build/, then ctest
#   bash scripts/test.sh --sanitize  the same under ASan + UBSan in build-asan/
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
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
