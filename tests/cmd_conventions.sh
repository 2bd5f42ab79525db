#!/bin/bash
# Every command follows the shared conventions: --help and --version exit 0
# on stdout, a bad option exits 2 with a one-line hint on stderr, and the man
# page documents every long option that --help lists.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_conventions
for exe in "$GF_BIN"/gf-*; do
  [ -x "$exe" ] && [ -f "$exe" ] || continue
  name=$(basename "$exe")
  case "$name" in *.*) continue ;; esac
  "$exe" --help >"$GF_SCRATCH/help.txt" 2>"$GF_SCRATCH/err.txt" && ok || bad "$name --help"
  [ ! -s "$GF_SCRATCH/err.txt" ] && ok || bad "$name --help wrote to stderr"
  grep -q "^Usage: $name" "$GF_SCRATCH/help.txt" && ok || bad "$name --help has no Usage line"
  v=$("$exe" --version) && [ "$v" = "$name $(cat "$GF_SRC/VERSION")" ] && ok || bad "$name --version: $v"
  set +e
  "$exe" --no-such-option >/dev/null 2>"$GF_SCRATCH/err.txt"; rc=$?
  set -e
  [ $rc = 2 ] && grep -q "^$name: unrecognized option" "$GF_SCRATCH/err.txt" && ok || bad "$name bad option: rc=$rc"
  man="$GF_SRC/man/$name.1"
  if [ -f "$man" ]; then
    ok
    for opt in $(grep -o -- '--[a-z][a-z0-9-]*' "$GF_SCRATCH/help.txt" | sort -u); do
      # roff escapes dashes: \-\-name
      esc=$(printf '%s' "$opt" | sed 's/-/\\\\-/g')
      grep -q -- "$esc" "$man" && ok || bad "$name: $opt is in --help but not in man/$name.1"
    done
  else
    bad "$name has no man page man/$name.1"
  fi
done
cmd_end
