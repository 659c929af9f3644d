#!/usr/bin/env bash
# The CLI as a user meets it: output, messages and exit codes (see README "Exit codes").
#   cli_test.sh MOCAPZ SHARED_DATA FIXTURES WORK
set -u
mocapz=$1 data=$2 fixtures=$3 work=$4
rm -rf "$work"; mkdir -p "$work"
passed=0 failed=0
check() {  # check NAME EXPECTED_CODE CMD...  (stdout+stderr in $work/out)
  local name=$1 want=$2; shift 2
  "$@" >"$work/out" 2>&1; local got=$?
  if [ "$got" = "$want" ]; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAIL $name: exit $got, expected $want"; sed 's/^/    /' "$work/out" | head -20; fi
}
contains() {  # contains NAME TEXT: the last command's output has TEXT
  if grep -qF -- "$2" "$work/out"; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAIL $1: output lacks '$2'"; sed 's/^/    /' "$work/out" | head -20; fi
}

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
else
  echo "*** WARNING: $data missing: CLI tests on real data SKIPPED ***"
fi

check "missing input" 3 "$mocapz" info "$work/does-not-exist"
contains "missing input named" "does-not-exist: no such file or folder"
check "no subcommand" 2 "$mocapz"
check "unknown option" 2 "$mocapz" info --bogus x
check "bad output extension" 2 "$mocapz" convert "$work/x.bvh" -o "$work/x.txt"
contains "bad output explained" "expected a .amc, .bvh or .csv name"

echo "cli: $passed passed, $failed failed"
[ "$failed" = 0 ]
