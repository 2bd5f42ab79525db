#!/bin/bash
# The bad-input corpus (tests/bad, listed in its README.md) through the
# commands: gf-inspect exits as the table says, with exactly one stderr line
# "gf-inspect: FILE: ..." naming the problem; gf-param (once it exists) fails on
# every file and leaves no output and no temporary file behind.
set -eu
bad_dir=${GF_TEST_BAD:-$GF_SRC/tests/bad}
mkdir -p "$GF_SCRATCH"
cd "$GF_SCRATCH"
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }

inspect=$GF_BIN/gf-inspect
param=$GF_BIN/gf-param
[ -x "$inspect" ] || { echo "cmd_bad_input: no $inspect" >&2; exit 1; }

rows=0
# | `file` | what | `STATUS` | `fragment` | exit |
while IFS='|' read -r _ file _ _ fragment code _; do
  file=$(printf '%s' "$file" | tr -d '` ')
  fragment=$(printf '%s' "$fragment" | sed 's/^ *`//; s/` *$//')
  code=$(printf '%s' "$code" | tr -d ' ')
  path=$bad_dir/$file
  rows=$((rows + 1))
  [ -f "$path" ] || { bad "$file: listed but missing"; continue; }

  set +e
  "$inspect" "$path" >out.txt 2>err.txt
  rc=$?
  set -e
  if [ "$code" = 1 ]; then
    if [ $rc = 1 ] && [ "$(wc -l <err.txt)" = 1 ] && grep -qF "gf-inspect: $path: " err.txt &&
      [ "$(cut -c1-$((${#path} + 14)) err.txt)" = "gf-inspect: $path: " ] &&
      grep -qF -- "$fragment" err.txt; then
      ok
    else
      bad "$file: gf-inspect exit $rc, stderr: $(head -c 300 err.txt)"
    fi
  else
    # Readable, with a defect gf-inspect must report.
    set +e
    "$inspect" --json "$path" >out.json 2>err.txt
    rc=$?
    set -e
    if [ $rc = 0 ] && python3 - "$fragment" out.json <<'PY'; then ok; else bad "$file: gf-inspect rc=$rc, no $fragment in --json: $(head -c 300 err.txt)"; fi
import json, sys
key, path = sys.argv[1], sys.argv[2]
d = json.load(open(path))
sys.exit(0 if d["defects"][key] > 0 else 1)
PY
  fi

  if [ -x "$param" ]; then
    rm -rf out && mkdir out
    echo previous >out/keep.obj
    set +e
    "$param" "$path" -o out/out.obj >/dev/null 2>err.txt
    rc=$?
    "$param" "$path" -o out/keep.obj >/dev/null 2>/dev/null
    set -e
    left=$(ls -A out)
    if [ $rc = 1 ] && [ "$(wc -l <err.txt)" = 1 ] && grep -q "^gf-param: " err.txt &&
      [ "$left" = keep.obj ] && [ "$(cat out/keep.obj)" = previous ]; then
      ok
    else
      bad "$file: gf-param exit $rc, left: $left, stderr: $(head -c 300 err.txt)"
    fi
  fi
done < <(grep '^| `' "$bad_dir/README.md")

[ $rows -ge 30 ] && ok || bad "only $rows rows in $bad_dir/README.md"
# Every file in the folder is listed.
for f in "$bad_dir"/*; do
  name=$(basename "$f")
  [ "$name" = README.md ] && continue
  grep -qF "| \`$name\` |" "$bad_dir/README.md" && ok || bad "$name is not listed in README.md"
done

echo "cmd_bad_input: $pass passed, $fail failed"
[ $fail = 0 ]
