#!/bin/bash
# mutation-check.sh - does the test suite catch real bugs?
#
# Applies, one at a time, a list of small deliberate bugs (mutations) to a
# copy of the working tree, rebuilds it, runs the release test suite, and
# reports which mutations survived (the suite still passed). Every listed
# mutation must be killed; the script exits 1 when one survives, 2 when a
# mutation no longer applies (its code moved or changed: update the list).
#
#   scripts/mutation-check.sh                 all mutations
#   scripts/mutation-check.sh uv16 seam-high  only these
#   scripts/mutation-check.sh --list          the list
# Environment: MUTATION_DIR (scratch, default /tmp/gf-mutation), JOBS,
# MUTATION_TESTS (a ctest -R regex to run fewer tests; default all).
#
# A mutation names a text that must occur exactly once under libgf/ and
# tools/ (so it follows the code when files move) and what replaces it.
# Not part of `make test`: it rebuilds once per mutation (minutes each).
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
work=${MUTATION_DIR:-/tmp/gf-mutation}
jobs=${JOBS:-$(nproc 2>/dev/null || echo 2)}

mutations() {
  python3 - <<'PY'
# name <TAB> why <TAB> search <TAB> replace  (\n for newlines)
M = [
  ("uv16", "field uv quantized by 65533 instead of formats/gfp.md's 65534",
   "#define GFP_UV16_SCALE 65534.0", "#define GFP_UV16_SCALE 65533.0"),
  ("seam-high", "a seam class takes the values of its HIGHEST perimeter index (formats/gimage.md 4.3: lowest)",
   "      gf_uf_union_low(parent, (uint32_t)(((k % P) + P) % P), (uint32_t)gf_param_mirror_pixel(C, k, P));",
   "      { uint32_t a_ = gf_uf_find(parent, (uint32_t)(((k % P) + P) % P)), b_ = gf_uf_find(parent, (uint32_t)gf_param_mirror_pixel(C, k, P)); if (a_ > b_) parent[b_] = a_; else if (b_ > a_) parent[a_] = b_; }"),
  ("seam-mate-off-by-one", "pixel k of a seam copy mated with C - k + 1 instead of C - k (formats/gimage.md 4.3)",
   "long gf_param_mirror_pixel(long c, long k, long per) { return ((c - k) % per + per) % per; }",
   "long gf_param_mirror_pixel(long c, long k, long per) { return ((c - k + 1) % per + per) % per; }"),
  ("border-mates-cycle", "the border-mate cycle of a group closes on its second member",
   "mate[keys[i].index] = (int32_t)keys[i + 1 < b ? i + 1 : a].index;",
   "mate[keys[i].index] = (int32_t)keys[i + 1 < b ? i + 1 : (a + 1 < b ? a + 1 : a)].index;"),
  ("tri-tmax-flip", "the triangle test's t <= tmax flipped to t >= tmax",
   "  if (!(tt > tmin && tt <= tmax))", "  if (!(tt > tmin && tt >= tmax))"),
  ("tri-sign-flip", "the triangle test's inside test flips one edge sign",
   "  if ((U < 0.0f || V < 0.0f || W < 0.0f) && (U > 0.0f || V > 0.0f || W > 0.0f))",
   "  if ((U < 0.0f || V < 0.0f || W > 0.0f) && (U > 0.0f || V > 0.0f || W < 0.0f))"),
  ("sample-rounding", "field sample positions computed in float (two roundings) instead of rounded once from double",
   "    p[k] = (float)(lo + s * (hi - lo));", "    p[k] = (float)lo + (float)s * ((float)hi - (float)lo);"),
  ("sample-offset", "field samples at cell corners (2i/2n) instead of cell centres ((2i+1)/2n)",
   "    double s = (2.0 * idx[q] + 1.0) / (2.0 * n);", "    double s = (2.0 * idx[q] + 0.0) / (2.0 * n);"),
  ("box-rounding", "the field box rounds its lower corner up instead of down",
   "    box_min[k] = round_down(lo[k] - m);", "    box_min[k] = round_up(lo[k] - m);"),
  ("field-kernel-bary", "the field build's packet kernel swaps the barycentrics of a quad's second triangle",
   "        const float Us = HU[q][b], Vs = V0[q][b], Ws = -D[q][b];",
   "        const float Us = HU[q][b], Vs = -D[q][b], Ws = V0[q][b];"),
]
for m in M:
    print("\t".join(s.replace("\n", "\\n") for s in m))
PY
}

if [ "${1:-}" = "--list" ]; then
  mutations | awk -F'\t' '{ printf "%-22s %s\n", $1, $2 }'
  exit 0
fi
want=" $* "

echo "mutation-check: copying the tree to $work/src"
mkdir -p "$work"
rm -rf "$work/src"
mkdir -p "$work/src"
(cd "$here" && git ls-files -co --exclude-standard -z | xargs -0 cp --parents -t "$work/src")
cmake -S "$work/src" -B "$work/build" -DCMAKE_BUILD_TYPE=Release >"$work/configure.log" 2>&1 ||
  { echo "mutation-check: configure failed ($work/configure.log)"; exit 2; }
build() { cmake --build "$work/build" -j "$jobs" >"$work/build.log" 2>&1; }
suite() {
  local r=(ctest --test-dir "$work/build" -j "$jobs" --stop-on-failure --timeout 600)
  [ -n "${MUTATION_TESTS:-}" ] && r+=(-R "$MUTATION_TESTS")
  "${r[@]}" >"$work/ctest.log" 2>&1
}
echo "mutation-check: building the unmutated tree"
build || { echo "mutation-check: the unmutated tree does not build ($work/build.log)"; exit 2; }
suite || { echo "mutation-check: the unmutated suite fails ($work/ctest.log)"; exit 2; }

survived=0 stale=0 killed=0
while IFS=$'\t' read -r name why search replace; do
  [ "$want" = "  " ] || case "$want" in *" $name "*) ;; *) continue ;; esac
  # apply.py prints the mutated file's path, or fails when SEARCH is not
  # found exactly once.
  file=$(python3 - "$work/src" "$search" "$replace" <<'PY'
import os, sys
root, search, replace = sys.argv[1], sys.argv[2].replace("\\n", "\n"), sys.argv[3].replace("\\n", "\n")
hits = []
for top in ("libgf", "tools"):
    for d, _, names in os.walk(os.path.join(root, top)):
        for n in names:
            if n.endswith((".c", ".h", ".cpp", ".glsl")):
                p = os.path.join(d, n)
                c = open(p, encoding="utf-8", errors="surrogateescape").read().count(search)
                hits += [p] * c
if len(hits) != 1:
    sys.exit("found %d times" % len(hits))
p = hits[0]
text = open(p, encoding="utf-8", errors="surrogateescape").read()
open(p + ".orig", "w", encoding="utf-8", errors="surrogateescape").write(text)
open(p, "w", encoding="utf-8", errors="surrogateescape").write(text.replace(search, replace))
print(p)
PY
  ) || { echo "STALE     $name: its code was not found exactly once"; stale=$((stale + 1)); continue; }
  rel=${file#"$work/src/"}
  if ! build; then
    echo "KILLED    $name ($rel): does not build"
    killed=$((killed + 1))
  elif suite; then
    echo "SURVIVED  $name ($rel): $why"
    survived=$((survived + 1))
  else
    first=$(grep -m1 -E '\*\*\*Failed|\(Failed\)|\*\*\*Timeout|Exception' "$work/ctest.log" | sed 's/^ *//')
    echo "KILLED    $name ($rel): ${first:-suite failed}"
    killed=$((killed + 1))
  fi
  mv "$file.orig" "$file"
done < <(mutations)
build || true
echo "mutation-check: $killed killed, $survived survived, $stale stale"
[ "$stale" = 0 ] || exit 2
[ "$survived" = 0 ]
