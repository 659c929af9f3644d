# The shell tests' checks (sourced by cli_test.sh, mpi_test.sh, untrusted_archive_test.sh):
# counts in $passed and $failed; each command's stdout and stderr in $work/out.
passed=0 failed=0
ok() { passed=$((passed + 1)); }
bad() { failed=$((failed + 1)); echo "FAIL $1"; [ -f "$work/out" ] && sed 's/^/    /' "$work/out" | head -20; }
check() {  # check NAME EXPECTED_CODE CMD...
  local name=$1 want=$2; shift 2
  "$@" >"$work/out" 2>&1; local got=$?
  if [ "$got" = "$want" ]; then ok; else bad "$name: exit $got, expected $want"; fi
}
contains() {  # contains NAME TEXT: the last command's output has TEXT
  if grep -qF -- "$2" "$work/out"; then ok; else bad "$1: output lacks '$2'"; fi
}
