#!/bin/bash
# valgrind.sh BUILD [JOBS [REGEX]]: valgrind memcheck over every unit test
# of BUILD (tests/test_*, as ctest runs them; only those REGEX matches when
# given) and over the whole pipeline of the
# commands on a closed genus-1 mesh (gf-param, gf-gimage, gf-field, gf-pack,
# gf-inspect and its --trace), JOBS at a time. Any error, or a leak that is
# definitely lost, fails it; each log is kept in BUILD/valgrind/. `make
# valgrind` runs it. Not part of ctest: it takes minutes (cmd_faults runs
# memcheck over one small run of each command instead).
set -eu
build=$(cd "${1:?usage: valgrind.sh BUILD [JOBS [REGEX]]}" && pwd)
jobs=${2:-2}
only=${3:-.}
src=$(cd "$(dirname "$0")/../.." && pwd)
command -v valgrind >/dev/null || {
  echo "valgrind.sh: valgrind is not installed" >&2
  exit 1
}
if grep -q '^GF_SANITIZE:BOOL=ON' "$build/CMakeCache.txt" 2>/dev/null; then
  echo "valgrind.sh: $build is a sanitizer build; give a plain one" >&2
  exit 1
fi
out=$build/valgrind
rm -rf "$out"
mkdir -p "$out/work"
VG="valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite"
export VG out

# One job: NAME DIR CMD...; prints "ok NAME SECONDS" or "FAIL NAME ...".
# Standard input is the file $VG_IN, or nothing.
run_one() {
  local name=$1 dir=$2 rc=0 t0 t1
  shift 2
  t0=$(date +%s.%N)
  (cd "$dir" && exec $VG --log-file="$out/$name.log" "$@") <"${VG_IN:-/dev/null}" >"$out/$name.out" 2>&1 || rc=$?
  t1=$(date +%s.%N)
  if [ "$rc" = 0 ] && [ ! -s "$out/$name.log" ]; then
    printf 'ok   %-24s %6.1f s\n' "$name" "$(echo "$t1 - $t0" | bc)"
  else
    printf 'FAIL %-24s exit %s, see %s\n' "$name" "$rc" "$out/$name.log"
  fi
}
export -f run_one

# The unit tests, from ctest's own list, in their build folder, after the
# fixtures they need (test_mesh_io reads the Draco files make_drc writes).
ctest --test-dir "$build" -R '^make_drc$' >/dev/null || true
tests=$(ctest --test-dir "$build" -N | sed -n 's/^ *Test *#[0-9]*: \(test_[a-z_0-9]*\)$/\1/p' |
  grep -E -- "$only" || true)
for t in $tests; do
  printf '%s\0%s\0%s\0' "$t" "$build/tests" "$build/tests/$t"
done | xargs -0 -r -n 3 -P "$jobs" bash -c 'run_one "$@"' _ >"$out/units.txt"

# The pipeline on a closed genus-1 mesh (10K faces), one stage after another.
bin=$build/tools
w=$out/work
{
  run_one pipe-param "$w" "$bin/gf-param" -q "$src/tests/data/genus-bob.obj" -o uv.obj
  run_one pipe-gimage "$w" "$bin/gf-gimage" -q --size 33 uv.obj -o g.exr
  run_one pipe-field "$w" "$bin/gf-field" -q --n 4 g.exr -o f.exr
  run_one pipe-pack "$w" "$bin/gf-pack" -q g.exr f.exr -o o.gfp
  run_one pipe-inspect "$w" "$bin/gf-inspect" --json uv.obj g.exr f.exr o.gfp
  printf '0.1 0.2 5 0 0 -1\n0 0 5 0 0 1\n3 0.1 0.2 -1 0 0\n' >"$w/rays.txt"
  VG_IN=$w/rays.txt run_one pipe-trace "$w" "$bin/gf-inspect" o.gfp --trace
} >"$out/pipeline.txt"

cat "$out/units.txt" "$out/pipeline.txt"
n=$(cat "$out/units.txt" "$out/pipeline.txt" | wc -l)
bad=$(cat "$out/units.txt" "$out/pipeline.txt" | grep -c '^FAIL' || true)
echo "valgrind.sh: $((n - bad)) of $n runs clean"
[ "$bad" = 0 ]
