#!/bin/bash
# Options no other command test covers, each by its effect on the output:
#  - gf-inspect -f: the format is forced, not sniffed (standard input and
#    named files);
#  - gf-param --corners (auto, length, salient), --no-fallback, -f, -v and
#    the methods authalic and iterative-authalic;
#  - gf-gimage --no-color and --no-normals: the channels are absent from the
#    EXR (gf-inspect --json, and exrheader where installed);
#  - --progress and --no-progress on every command that has them (gf-param,
#    gf-gimage, gf-field, gf-pack): progress lines ("\rgf-x: stage  N%") on
#    stderr only with --progress or a terminal (script(1) gives one), never
#    with --no-progress, and never on stdout.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_options
need_tools gf-inspect gf-param gf-gimage gf-field gf-pack
rm -rf ./*
P="$GF_BIN/gf-param"
G="$GF_BIN/gf-gimage"
F="$GF_BIN/gf-field"
K="$GF_BIN/gf-pack"
I="$GF_BIN/gf-inspect"
D="$GF_TEST_DATA"
MASK=$D/holes-face-mask.off

# A k x k vertex grid of integer x, y (exact in every format) and z from
# the expression Z over i and j.
grid() { # NX NY Z
  awk -v nx="$1" -v ny="$2" 'BEGIN {
    for (j = 0; j <= ny; j++) for (i = 0; i <= nx; i++) printf "v %d %d %d\n", i, j, '"$3"'
    for (j = 0; j < ny; j++) for (i = 0; i < nx; i++) {
      a = j * (nx + 1) + i + 1; b = a + nx + 1
      printf "f %d %d %d\nf %d %d %d\n", a, a + 1, b + 1, a, b + 1, b } }'
}

# ---- gf-inspect -f ---------------------------------------------------------------
expect 0 "$I" --json "$MASK"
cp out.txt mask.json
expect 0 "$I" --json -f off - <"$MASK"
check out.txt 'd["file"] == "-" and d["format"] == "off"' \
  'all(d[k] == json.load(open("mask.json"))[k] for k in ("vertices", "faces", "edges", "boundary_loops", "genus"))'
# Forced to the wrong format, the same bytes fail as that format.
expect_msg 1 "not an OBJ mesh" "$I" -f obj - <"$MASK"
expect_msg 1 "not a PLY file" "$I" -f ply - <"$MASK"
# Named files too: an OFF mesh read as OBJ fails, one named .dat reads as OFF.
expect_msg 1 "holes-face-mask.off: .*not an OBJ mesh" "$I" -f obj "$MASK"
cp "$MASK" mask.dat
expect 0 "$I" --json -f off mask.dat
check out.txt 'd["format"] == "off" and d["faces"] == 8288'
expect_msg 2 "unknown mesh format 'xyz'" "$I" -f xyz "$MASK"

# ---- gf-param -f -------------------------------------------------------------------
expect 0 "$P" -q "$MASK" -m tutte --augment 0 -o mask.obj
expect 0 "$P" -q "$MASK" -m tutte --augment 0 -o - -f ply
head -n 1 out.txt | grep -qx ply && ok || bad "-o - -f ply: not PLY: $(head -c 100 out.txt)"
cp out.txt stdout.ply
# The format wins over the name; a name without a known extension needs -f.
expect 0 "$P" -q "$MASK" -m tutte --augment 0 -o mask-ply.dat -f ply
cmp -s mask-ply.dat stdout.ply && ok || bad "-o mask-ply.dat -f ply differs from -o - -f ply"
expect 0 "$P" -q "$MASK" -m tutte --augment 0 -o forced.obj -f ply
cmp -s forced.obj stdout.ply && ok || bad "-o forced.obj -f ply is not the PLY"
expect 0 "$P" -q "$MASK" -m tutte --augment 0 -o mask-obj.dat -f obj
cmp -s mask-obj.dat mask.obj && ok || bad "-f obj differs from .obj"
expect 0 "$P" -q "$MASK" -m tutte --augment 0 -o - -f ply --binary
cp out.txt stdout-bin.ply
grep -a -q "^format binary_little_endian" stdout-bin.ply && ok || bad "-f ply --binary is not binary"
expect 0 "$I" --json -f ply - <stdout-bin.ply
check out.txt 'd["has_uv"] and d["flipped_triangles"] == 0 and d["faces"] == 8296'
expect_msg 2 "'stl' is not obj, ply or glb" "$P" "$MASK" -o x.obj -f stl
expect_msg 2 "must end in .obj, .ply or .glb" "$P" "$MASK" -o x.dat
absent x.obj
absent x.dat

# ---- gf-param -v ---------------------------------------------------------------------
# One line by default; -v adds the cut, the seams and the steps' times.
expect 0 "$P" "$D/genus-bob.obj" -o bob.obj --augment 0 --iterations 2
[ "$(wc -l <err.txt)" = 1 ] && ok || bad "default: not one line: $(cat err.txt)"
expect 0 "$P" -v "$D/genus-bob.obj" -o bob-v.obj --augment 0 --iterations 2
[ "$(wc -l <err.txt)" -ge 2 ] && ok || bad "-v: one line only: $(cat err.txt)"
has "^gf-param: cut [0-9]* edges" err.txt
has "seam pairs" err.txt
has "seconds: prepare [0-9.]*, cut" err.txt
cmp -s bob.obj bob-v.obj && ok || bad "-v changed the output"
expect 0 "$P" -v -q "$D/genus-bob.obj" -o bob-q.obj --augment 0 --iterations 2
[ ! -s err.txt ] && ok || bad "-v -q printed: $(cat err.txt)"

# ---- gf-param -m authalic, iterative-authalic ------------------------------------------
# On the 7-holed mask (cut to a disk). Measured: authalic area distortion
# (area_mean) 25.9, iterative-authalic 1.96 after its 15 default
# iterations; with --iterations 3 it stops after 3.
for m in authalic iterative-authalic; do
  expect 0 "$P" -q "$MASK" -m "$m" --augment 0 --json -o "mask-$m.obj"
  cp out.txt "mask-$m.json"
done
expect 0 "$P" -q "$MASK" -m iterative-authalic --iterations 3 --augment 0 --json -o mask-ia3.obj
cp out.txt mask-ia3.json
check mask-authalic.json 'd["method"] == d["method_requested"] == "authalic" and d["fallback"] is False' \
  'd["flipped_triangles"] == 0 and d["iterations"] == 0 and d["boundary_loops"] == 7'
check mask-iterative-authalic.json \
  'd["method"] == d["method_requested"] == "iterative-authalic" and d["fallback"] is False' \
  'd["flipped_triangles"] == 0 and d["iterations"] > 3' \
  'd["area_mean"] < json.load(open("mask-authalic.json"))["area_mean"] / 4' \
  'd["area_mean"] < 4'
check mask-ia3.json 'd["iterations"] == 3 and d["method"] == "iterative-authalic"' \
  'json.load(open("mask-iterative-authalic.json"))["area_mean"] < d["area_mean"] < json.load(open("mask-authalic.json"))["area_mean"]'
cmp -s mask-authalic.obj mask-iterative-authalic.obj && bad "authalic = iterative-authalic" || ok
expect 0 "$I" --json mask-authalic.obj mask-iterative-authalic.obj
check out.txt 'all(x["has_uv"] and x["flipped_triangles"] == 0 and x["uv_outside_unit_square"] == 0 for x in d)' \
  'all(x["boundary_loops"] == 1 and x["components"] == 1 for x in d)'

# ---- gf-param --no-fallback ------------------------------------------------------------
# A rough 12 x 12 height field (z up to 10 over unit steps): the authalic map
# flips triangles on it (measured: 96), so gf-param falls back to the mean
# value map; with --no-fallback it fails instead, leaving nothing.
grid 12 12 '(i * i * 7 + j * j * 3 + i * j * 5) % 11' >rough.obj
expect 0 "$P" -q rough.obj -o rough-uv.obj -m authalic --augment 0 --json
check out.txt 'd["fallback"] is True and d["method_requested"] == "authalic"' \
  'd["method"] == "mean-value" and d["method_flips"] > 0 and d["flipped_triangles"] == 0'
expect 0 "$P" rough.obj -o rough-uv.obj -m authalic --augment 0
has "mean-value\|fall" err.txt
expect_msg 1 "flipped or flat after the authalic map (fallback disabled)" \
  "$P" rough.obj -o rough-nf.obj -m authalic --augment 0 --no-fallback
absent rough-nf.obj
ls -a | grep -q '\.tmp' && bad "a temporary file left behind" || ok
# Where the method needs no fallback, --no-fallback changes nothing.
expect 0 "$P" -q "$MASK" -m authalic --augment 0 -o mask-nf.obj --no-fallback
cmp -s mask-nf.obj mask-authalic.obj && ok || bad "--no-fallback changed a map that needed none"

# ---- gf-param --corners ----------------------------------------------------------------
# A flat 8 x 4 rectangle: its four corners are the only salient boundary
# vertices (90 degrees), 4 and 8 apart along the boundary of 24. salient (and
# auto, which takes salient when four qualify) puts them on the square's
# corners; length spaces the corners 6 apart from the sharpest vertex, so at
# most two are rectangle corners. The boundary coordinate t runs around the
# rectangle from (0,0).
grid 8 4 0 >rect.obj
for r in auto length salient; do
  expect 0 "$P" -q rect.obj -o "rect-$r.obj" --corners "$r" --augment 0 --iterations 2
  # The positions whose uv is a corner of the unit square.
  awk '/^v / { n++; x[n] = $2; y[n] = $3 } /^vt / { t++; if (($2 == 0 || $2 == 1) && ($3 == 0 || $3 == 1)) print x[t] + 0, y[t] + 0 }' \
    "rect-$r.obj" | sort >"corners-$r.txt"
done
printf '0 0\n0 4\n8 0\n8 4\n' >rect-corners.txt
cmp -s corners-salient.txt rect-corners.txt && ok || bad "--corners salient: uv corners at $(tr '\n' ';' <corners-salient.txt)"
cmp -s rect-auto.obj rect-salient.obj && ok || bad "--corners auto differs from salient on a rectangle"
python3 - corners-length.txt <<'PY' && ok || bad "--corners length: uv corners at $(tr '\n' ';' <corners-length.txt)"
import sys
pts = [tuple(map(float, l.split())) for l in open(sys.argv[1])]
def t(x, y):  # the boundary coordinate, counter-clockwise from (0, 0)
    if y == 0: return x
    if x == 8: return 8 + y
    if y == 4: return 12 + 8 - x
    return 20 + 4 - y
ts = sorted(t(*p) for p in pts)
gaps = [(ts[(k + 1) % 4] - ts[k]) % 24 for k in range(4)]
rect = sum(p in {(0, 0), (8, 0), (8, 4), (0, 4)} for p in pts)
assert len(pts) == 4 and gaps == [6, 6, 6, 6] and rect <= 2, (pts, gaps)
PY
expect_msg 2 "--corners" "$P" rect.obj -o x.obj --corners sharp
absent x.obj

# ---- gf-gimage --no-color, --no-normals ------------------------------------------------
# A torus with uv and vertex colors (OBJ "v x y z r g b").
awk 'BEGIN { m = 24; pi = atan2(0, -1)
  for (j = 0; j <= m; j++) for (i = 0; i <= m; i++) {
    a = 2 * pi * (i % m) / m; b = 2 * pi * (j % m) / m
    printf "v %.9g %.9g %.9g %.3f %.3f 0.5\n", (1 + 0.35 * cos(b)) * cos(a), (1 + 0.35 * cos(b)) * sin(a), 0.35 * sin(b), (i % m) / m, (j % m) / m
  }
  for (j = 0; j <= m; j++) for (i = 0; i <= m; i++) printf "vt %.17g %.17g\n", i / m, j / m
  for (j = 0; j < m; j++) for (i = 0; i < m; i++) {
    p = j * (m + 1) + i + 1; q = p + 1; r = p + m + 2; s = p + m + 1
    printf "f %d/%d %d/%d %d/%d\nf %d/%d %d/%d %d/%d\n", p, p, q, q, r, r, p, p, r, r, s, s
  } }' >ctorus.obj
expect 0 "$G" -q --size 33 ctorus.obj -o c-all.exr
expect 0 "$G" -q --size 33 --no-color ctorus.obj -o c-nocolor.exr
expect 0 "$G" -q --size 33 --no-normals ctorus.obj -o c-nonormals.exr
expect 0 "$G" -q --size 33 --no-normals --no-color ctorus.obj -o c-p.exr
expect 0 "$I" --json c-all.exr c-nocolor.exr c-nonormals.exr c-p.exr
cp out.txt channels.json
check channels.json \
  'sorted(d[0]["channels"]) == ["B", "G", "N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z", "R"] and d[0]["has_colors"] is True' \
  'sorted(d[1]["channels"]) == ["N.X", "N.Y", "N.Z", "P.X", "P.Y", "P.Z"] and d[1]["has_colors"] is False' \
  'sorted(d[2]["channels"]) == ["B", "G", "P.X", "P.Y", "P.Z", "R"] and d[2]["has_colors"] is True' \
  'sorted(d[3]["channels"]) == ["P.X", "P.Y", "P.Z"] and d[3]["has_colors"] is False' \
  'all(x["watertight"] and x["valid"] for x in d)' \
  'len(set(json.dumps([x["bbox_min"], x["bbox_max"], x["welded_vertices"]]) for x in d)) == 1'
# Smaller files without them.
[ "$(stat -c %s c-p.exr)" -lt "$(stat -c %s c-nonormals.exr)" ] &&
  [ "$(stat -c %s c-nonormals.exr)" -lt "$(stat -c %s c-all.exr)" ] && ok || bad "no smaller files"
if have exrheader "the channel lists through exrheader"; then
  for f in c-all c-nocolor c-nonormals c-p; do
    expect 0 exrheader "$f.exr"
    # the channel names, one a line, from "    P.X, 32-bit floating-point, ..."
    sed -n 's/^    \([A-Z.]*\), .*/\1/p' out.txt | sort | tr '\n' ' ' >"$f.ch"
  done
  [ "$(cat c-all.ch)" = "B G N.X N.Y N.Z P.X P.Y P.Z R " ] && ok || bad "exrheader c-all: $(cat c-all.ch)"
  [ "$(cat c-nocolor.ch)" = "N.X N.Y N.Z P.X P.Y P.Z " ] && ok || bad "exrheader --no-color: $(cat c-nocolor.ch)"
  [ "$(cat c-nonormals.ch)" = "B G P.X P.Y P.Z R " ] && ok || bad "exrheader --no-normals: $(cat c-nonormals.ch)"
  [ "$(cat c-p.ch)" = "P.X P.Y P.Z " ] && ok || bad "exrheader both: $(cat c-p.ch)"
fi

# ---- --progress, --no-progress -----------------------------------------------------------
# Inputs for gf-field and gf-pack.
expect 0 "$G" -q --size 33 --no-error ctorus.obj -o prog.exr
expect 0 "$F" -q --n 4 prog.exr -o prog-f.exr
# progress FILE: the progress lines of FILE ("\r" then "gf-x: stage  N%").
progress() { tr '\r' '\n' <"$1" | grep -c '^gf-[a-z]*: [a-z ]* *[0-9]*%$' || true; }
# run_cmd NAME: the command NAME and its arguments for a quick run. One
# thread: libgf reports progress from the calling thread only, and with two
# a loaded machine's other thread may do all of a small job.
run_cmd() {
  case $1 in
    gf-param) echo "$P" -j 1 rough.obj -o prog-uv.obj --augment 0 --iterations 2 ;;
    gf-gimage) echo "$G" -j 1 --size 33 ctorus.obj -o prog-g.exr ;;
    gf-field) echo "$F" -j 1 --n 4 prog.exr -o prog-f2.exr ;;
    gf-pack) echo "$K" -j 1 prog.exr prog-f.exr -o prog.gfp ;;
  esac
}
for c in gf-param gf-gimage gf-field gf-pack; do
  read -r -a cmd <<<"$(run_cmd "$c")"
  # Not a terminal: none by default, some with --progress, none with
  # --no-progress; never on stdout; the summary line still comes.
  expect 0 "${cmd[@]}"
  [ "$(progress err.txt)" = 0 ] && ok || bad "$c: progress without a terminal or --progress"
  expect 0 "${cmd[@]}" --progress
  [ "$(progress err.txt)" -ge 1 ] && ok || bad "$c --progress: no progress line: $(head -c 300 err.txt)"
  [ "$(progress out.txt)" = 0 ] && ok || bad "$c --progress: progress on stdout"
  grep -q "gf-[a-z]*: \(prog\|rough\)[-a-z0-9.]*: " err.txt && ok || bad "$c --progress: the summary line is gone: $(cat err.txt)"
  expect 0 "${cmd[@]}" --no-progress
  [ "$(progress err.txt)" = 0 ] && ok || bad "$c --no-progress: progress shown"
  # --json on stdout stays a clean JSON document with --progress.
  expect 0 "${cmd[@]}" --progress --json
  check out.txt 'isinstance(d, dict) and len(d) > 3'
  [ "$(progress err.txt)" -ge 1 ] && ok || bad "$c --progress --json: no progress line"
done
# A terminal (script(1) runs each command on a pseudo-terminal): progress by
# default, none with --no-progress.
if have script "the progress checks on a terminal"; then
  for c in gf-param gf-gimage gf-field gf-pack; do
    line=$(run_cmd "$c")
    rc=0
    script -qec "$line" /dev/null </dev/null >tty.txt 2>&1 || rc=$?
    [ "$rc" = 0 ] && [ "$(progress tty.txt)" -ge 1 ] && ok ||
      bad "$c on a terminal: exit $rc, no progress: $(head -c 300 tty.txt)"
    rc=0
    script -qec "$line --no-progress" /dev/null </dev/null >tty.txt 2>&1 || rc=$?
    [ "$rc" = 0 ] && [ "$(progress tty.txt)" = 0 ] && grep -q "gf-[a-z]*: \(prog\|rough\)[-a-z0-9.]*: " tty.txt && ok ||
      bad "$c --no-progress on a terminal: exit $rc: $(head -c 300 tty.txt)"
  done
fi

cmd_end
