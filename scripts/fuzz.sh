#!/bin/sh
# make fuzz: builds the libFuzzer targets with clang in BUILD and runs each
# one for SECONDS (default 60) from its seed corpus. New corpus entries go to
# BUILD/corpus/NAME; crashes to BUILD/crashes/NAME: copy a crash into
# tests/fuzz/regressions/NAME/ once fixed, so the replay test keeps it fixed.
set -eu
build=${1:-build-fuzz}
seconds=${2:-60}
src=$(cd "$(dirname "$0")/.." && pwd)
CC=clang CXX=clang++ cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGF_FUZZ=ON >/dev/null
targets=${FUZZ_TARGETS:-"mesh gimage field gfp options scene gltf"}
for t in $targets; do cmake --build "$build" -j "$(nproc)" --target "fuzz_$t" >/dev/null; done
status=0
for t in $targets; do
  mkdir -p "$build/corpus/$t" "$build/crashes/$t"
  cp -n "$src/tests/fuzz/corpus/$t/"* "$build/corpus/$t/" 2>/dev/null || true
  echo "== fuzz_$t for ${seconds}s"
  if ! "$build/tests/fuzz_$t" -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 \
      -artifact_prefix="$build/crashes/$t/" -print_final_stats=1 "$build/corpus/$t" \
      >"$build/fuzz_$t.log" 2>&1; then
    echo "fuzz_$t: CRASH, see $build/fuzz_$t.log and $build/crashes/$t/" >&2
    status=1
  fi
  grep -E "stat::number_of_executed_units|stat::new_units_added" "$build/fuzz_$t.log" | tr '\n' ' '
  echo
done
exit $status
