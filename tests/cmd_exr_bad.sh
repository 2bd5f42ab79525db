#!/bin/bash
# gf-inspect on the bad geometry images and fields of tests/bad/exr (listed
# in its README.md): exit status 1 and exactly one stderr line
# "gf-inspect: FILE: ..." for each, never a crash or a hang (10 s each).
# tests/test_exr_bad.c checks the library's status and message per file.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
bad_dir=${GF_TEST_BAD:-$GF_SRC/tests/bad}/exr
cmd_begin cmd_exr_bad
inspect=$GF_BIN/gf-inspect
[ -x "$inspect" ] || {
  echo "cmd_exr_bad: no $inspect" >&2
  exit 1
}
rows=0
while IFS='|' read -r _ file _ _ _ _ _; do
  file=${file//[\` ]/}
  path=$bad_dir/$file
  rows=$((rows + 1))
  [ -f "$path" ] || {
    bad "$file: listed but missing"
    continue
  }
  rc=0
  timeout 10 "$inspect" "$path" >out.txt 2>err.txt || rc=$?
  mapfile -t err <err.txt
  if [ $rc = 1 ] && [ ${#err[@]} = 1 ] && [[ ${err[0]} == "gf-inspect: $path: "* ]]; then
    ok
  else
    bad "$file: gf-inspect exit $rc, stderr: ${err[*]:0:3}"
  fi
  # --json fails the same way, its report on stdout an object naming the file
  # and the error, the line stderr has (every 8th file: time).
  [ $((rows % 8)) = 1 ] || continue
  rc=0
  timeout 10 "$inspect" --json "$path" >out.json 2>err.txt || rc=$?
  if [ $rc = 1 ] && python3 -c '
import json, sys
d = json.load(open("out.json"))
line = open("err.txt").read().strip()
sys.exit(not (d["file"] == sys.argv[1] and d["error"] and d["error"] in line))' "$path"; then
    ok
  else
    bad "$file: gf-inspect --json exit $rc: $(head -c 300 out.json)"
  fi
done < <(grep '^| `' "$bad_dir/README.md")
[ $rows -ge 40 ] && ok || bad "only $rows rows in $bad_dir/README.md"
cmd_end
