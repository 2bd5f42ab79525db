#!/bin/bash
# ctest-all.sh BUILD [CTEST ARGS...]: ctest over BUILD (the Makefile's test
# targets run it). With GF_REQUIRE_ALL=1 (`make test` under CI=true) a test
# that ctest reports as skipped (exit 77, or a missing fixture) fails the
# run as well: CI installs every package in scripts/debian-packages.txt, so
# nothing may be skipped there. The tests themselves also see GF_REQUIRE_ALL
# and fail, naming the reason, where they would have skipped.
set -u
build=${1:?usage: ctest-all.sh BUILD [CTEST ARGS...]}
shift
log=$build/ctest-all.log
mkdir -p "$build"
rc=0
ctest --test-dir "$build" --output-on-failure "$@" 2>&1 | tee "$log"
rc=${PIPESTATUS[0]}
# ctest prints "  N/M Test #K: name ....***Skipped  0.1 sec" and, at the
# end, "The following tests did not run:" with "(Skipped)" lines.
skips=$(grep -E '\*\*\*Skipped|\(Skipped\)|\(Disabled\)' "$log" | grep -v -E '^\s*[0-9]+/[0-9]+ Test' || true)
n=$(grep -c -E '^\s*[0-9]+/[0-9]+ Test +#[0-9]+: .*\*\*\*Skipped' "$log" || true)
if [ "$n" != 0 ]; then
  echo "ctest-all.sh: $n tests skipped in $build:"
  echo "$skips" | sed 's/^/  /'
  # Their reasons, from the tests' own output (SKIP: and KNOWN: lines, cmdlib.sh and
  # test_support.c).
  grep -h -E '^(SKIP|KNOWN): ' "$build"/Testing/Temporary/LastTest*.log 2>/dev/null | sort -u | sed 's/^/  /' || true
  if [ "${GF_REQUIRE_ALL:-0}" = 1 ]; then
    echo "ctest-all.sh: GF_REQUIRE_ALL=1 (CI=true): a skipped test is a failure" >&2
    [ "$rc" != 0 ] || rc=1
  fi
fi
exit "$rc"
