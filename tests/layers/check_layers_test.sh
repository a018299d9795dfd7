#!/usr/bin/env bash
# tools/check_layers on hand-written graphs: a forbidden edge fails naming it (directly and through
# another target), a clean graph passes. Usage: check_layers_test.sh TOOLS/check_layers TESTS/layers
set -uo pipefail
check="$1"
dir="$2"
failures=0
expect() {  # expect WHAT: fails the test with WHAT when the previous condition was false
  echo "FAIL: $1"
  failures=$((failures + 1))
}

out=$("$check" --dot "$dir/forbidden.dot")
rc=$?
echo "$out"
[ "$rc" -eq 1 ] || expect "forbidden.dot: exit 1, got $rc"
grep -qxF "check_layers: forbidden edge palpa_estimation -> palpa_fri: estimation knows no device" <<<"$out" ||
  expect "forbidden.dot: the estimation -> fri edge is named"
grep -qF "check_layers: forbidden edge palpactl -> palpa_helper -> palpa_daemon: palpactl links" <<<"$out" ||
  expect "forbidden.dot: palpactl's path to the daemon is named"
grep -qxF "check_layers: forbidden edge palpactl -> palpa_helper -> palpa_daemon -> palpa_sim_world: the product never links the simulator" <<<"$out" ||
  expect "forbidden.dot: the product's path to the simulator is named"

out=$("$check" --dot "$dir/clean.dot")
rc=$?
echo "$out"
[ "$rc" -eq 0 ] || expect "clean.dot: exit 0, got $rc"
grep -qF "no forbidden edge" <<<"$out" || expect "clean.dot: says no forbidden edge"

"$check" --no-such-option >/dev/null 2>&1
rc=$?
[ "$rc" -eq 2 ] || expect "an unknown option: exit 2, got $rc"

[ "$failures" -eq 0 ]
