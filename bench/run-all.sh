#!/bin/sh
# Runs every bench/run-*.sh with the build folder and an output folder.
set -eu
build=${1:-build}
out=${2:-$build/bench}
mkdir -p "$out"
here=$(cd "$(dirname "$0")" && pwd)
status=0
for s in "$here"/run-*.sh; do
  [ "$s" = "$here/run-all.sh" ] && continue
  [ -f "$s" ] || continue
  echo "== $(basename "$s")"
  sh "$s" "$build" "$out" || { echo "bench: $(basename "$s") failed" >&2; status=1; }
done
echo "bench: results in $out"
exit $status
