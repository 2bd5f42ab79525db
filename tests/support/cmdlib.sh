# tests/support/cmdlib.sh - the harness the command tests (tests/cmd_*.sh)
# share. Source it after `set -eu`, then call cmd_begin:
#   . "$GF_SRC/tests/support/cmdlib.sh"
#   cmd_begin cmd_x          # creates and enters $GF_SCRATCH
#   expect 0 "$GF_BIN/gf-x" in -o out; has "pattern" err.txt; ...
#   cmd_end                  # "cmd_x: P passed, F failed"; fails when F > 0
# Every check counts one pass or one failure; a failure prints "FAIL: why"
# on stderr.

pass=0
fail=0
known=0
cmd_name=${0##*/}
cmd_name=${cmd_name%.sh}

ok() { pass=$((pass + 1)); }
bad() {
  fail=$((fail + 1))
  echo "FAIL: $*" >&2
}
# A failure already reported to the owner of the file at fault: printed, and
# counted as a failure only with GF_STRESS_STRICT=1.
known() {
  if [ "${GF_STRESS_STRICT:-0}" = 1 ]; then bad "$*"; else
    known=$((known + 1))
    echo "KNOWN: $*" >&2
  fi
}

# cmd_begin NAME: the name for the summary; enters a scratch folder of its own.
cmd_begin() {
  cmd_name=$1
  mkdir -p "$GF_SCRATCH"
  cd "$GF_SCRATCH"
}

# cmd_end: the summary line; the status of the test.
cmd_end() {
  echo "$cmd_name: $pass passed, $fail failed"
  [ "$fail" = 0 ]
}

# need_tools gf-a gf-b...: ends the test, passing, when one is not built.
need_tools() {
  local t
  for t in "$@"; do
    if [ ! -x "$GF_BIN/$t" ]; then
      echo "$cmd_name: $t is not built; skipped"
      echo "$cmd_name: 0 passed, 0 failed"
      exit 0
    fi
  done
}

# expect STATUS CMD...: runs CMD, stdout to out.txt, stderr to err.txt; the
# exit status must be STATUS.
expect() {
  local want=$1 rc=0
  shift
  "$@" >out.txt 2>err.txt || rc=$?
  if [ "$rc" = "$want" ]; then ok; else bad "exit $rc (want $want): $*: $(head -c 300 err.txt)"; fi
}

# expect_msg STATUS PATTERN CMD...: as expect, and stderr must match PATTERN
# (grep); one check.
expect_msg() {
  local want=$1 pattern=$2 rc=0
  shift 2
  "$@" >out.txt 2>err.txt || rc=$?
  if [ "$rc" = "$want" ] && grep -q -- "$pattern" err.txt; then ok; else
    bad "$* -> exit $rc (want $want), stderr: $(head -c 300 err.txt)"
  fi
}

# has PATTERN FILE: FILE has a line matching PATTERN (grep).
has() { if grep -q -- "$1" "$2"; then ok; else bad "$2 lacks '$1': $(head -c 300 "$2")"; fi; }
# absent FILE: nothing was left at FILE.
absent() { if [ ! -e "$1" ]; then ok; else bad "$1 was left behind"; fi; }

# json FILE EXPR: prints the Python expression EXPR over d, FILE's JSON.
json() { python3 -c "import json,sys; d=json.load(open('$1')); print($2)"; }

# check FILE EXPR...: each Python expression over d (FILE's JSON, or the
# list of its lines' JSON documents, as gf-inspect --json prints for several
# files) must be True; one check each, all in one Python process (json and
# math are there).
check() {
  local file=$1 line n=0
  shift
  while IFS= read -r line; do
    n=$((n + 1))
    case $line in
      ok) ok ;;
      *) bad "$file: $line" ;;
    esac
  done < <(python3 - "$file" "$@" <<'PY'
import json, math, sys
text = open(sys.argv[1]).read()
try:
    try:
        d = json.loads(text)
    except ValueError:
        d = [json.loads(line) for line in text.splitlines() if line.strip()]
except Exception as e:
    for _ in sys.argv[2:]:
        print("not JSON: %s" % e)
    sys.exit(0)
for expr in sys.argv[2:]:
    try:
        v = eval(expr, {"json": json, "math": math, "d": d})
    except Exception as e:
        v = "%s: %s" % (type(e).__name__, e)
    print("ok" if v is True else "%s is %r" % (expr, v))
PY
  )
  [ "$n" = $# ] || bad "$file: $# checks asked, $n answered"
}
