#!/bin/sh
# bench/run-table1.sh BUILD_DIR OUT_DIR: the rows of Table 1 of Li et al.
# (EG 2006), on meshes of its face counts made from what the repository holds
# (bench/table1-meshes.py: a UV sphere of 1,922 faces, a torus of 7,938,
# disk-mountain's 50,562, holes-face-mask cut into 9 (74,592) and genus-bob
# cut into 9 (96,192)), with gf's seconds per stage beside the paper's and
# beside two anchors measured in the same run:
#   - gf-param (default method) against CGAL's plain discrete conformal map
#     onto a square (gf-param --method conformal --no-fallback: gf's cut,
#     then CGAL's Discrete_conformal_map with a square border);
#   - gf-field (n = 24, -j THREADS, the whole process: reading, building,
#     writing the EXR) against Embree 3 in robust mode tracing the same
#     chords through the same geometry-image triangles on the same number of
#     threads, the tracing alone, nothing written (bench/bench_embree.c).
# Method: every command is one whole process, timed from its start to its
# exit (wall seconds, and user + system processor seconds); gf-field and the Embree
# anchor take the median of REPEAT runs (default 3). On a shared machine the
# processor seconds are the steadier figure: ratios are printed for both.
# The geometry image is 257 x 257 (gf-gimage --size 257 --no-error).
# Leaves table1.csv in OUT_DIR and the table on stdout.
#   GF_BENCH_THREADS=2  GF_BENCH_REPEAT=3  GF_FIELD_N=24
set -eu
build=${1:-build}
out=${2:-$build/bench}
mkdir -p "$out"
here=$(cd "$(dirname "$0")" && pwd)
threads=${GF_BENCH_THREADS:-2}
repeat=${GF_BENCH_REPEAT:-3}
n=${GF_FIELD_N:-24}
tools="$build/tools"
for t in gf-param gf-gimage gf-field; do
  if [ ! -x "$tools/$t" ]; then
    echo "run-table1: $tools/$t is not built" >&2
    exit 1
  fi
done
command -v python3 >/dev/null 2>&1 || {
  echo "run-table1: needs python3 (scripts/debian-packages.txt)" >&2
  exit 1
}
embree="$build/bench/bench_embree"
[ -x "$embree" ] || {
  echo "run-table1: no $embree (Embree 3 not found at configure time): no gf-field anchor" >&2
  embree=""
}
work="$out/table1"
mkdir -p "$work"
python3 "$here/table1-meshes.py" "$here/../tests/data" "$work/meshes" >/dev/null

# timed LOG CMD...: runs CMD (stdout to LOG.out, stderr to LOG.err) and
# prints "wall_seconds cpu_seconds exit_status" (cpu: user + system of the
# process and its children).
timed() {
  log=$1
  shift
  python3 -c '
import resource, subprocess, sys, time
log = sys.argv[1]
def cpu():
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime
with open(log + ".out", "wb") as o, open(log + ".err", "wb") as e:
    c0, t0 = cpu(), time.monotonic()
    rc = subprocess.call(sys.argv[2:], stdout=o, stderr=e)
    wall, c = time.monotonic() - t0, cpu() - c0
print("%.3f %.3f %d" % (wall, c, rc))
' "$log" "$@"
}

# median FILE COLUMN: the median of a column of numbers.
median() {
  sort -g -k "$2" "$1" | awk -v c="$2" '{ v[NR] = $c } END { m = int((NR + 1) / 2);
    if (NR % 2) print v[m]; else printf "%.3f\n", (v[m] + v[m + 1]) / 2 }'
}

# The paper's Table 1 (S. Li, Z. Fan, X. Yin, K. Mueller, A. Kaufman and
# X. Gu, "Real-time Reflection using Ray Tracing with Geometry Field", EG
# 2006 Short Papers, doi:10.2312/egs.20061021), per-stage seconds as ranges
# over its five rows (sphere 1,922 faces to ~100K): the exact per-row
# figures were not at hand when this was written.
paper_param="15-250"
paper_gimage="0.8-20"
paper_field="420-672"

csv="$out/table1.csv"
echo "mesh,faces,param_s,param_cpu_s,dcm_s,dcm_cpu_s,dcm_rc,gimage_s,gimage_cpu_s,field_s,field_cpu_s,field_hits,embree_s,embree_cpu_s,embree_way,embree_hits,field_over_embree,field_over_embree_cpu,param_over_dcm,param_over_dcm_cpu,field_compute_s,field_trace_cpu_s,pack_s,pack_cpu_s,chain_s,chain_cpu_s" >"$csv"
for name in sphere-1922 torus-7938 mountain mask-x9 bob-x9; do
  mesh="$work/meshes/$name.obj"
  faces=$(grep -c '^f ' "$mesh")
  uv="$work/$name.uv.obj"
  gi="$work/$name.gimage.exr"
  fi="$work/$name.field.exr"
  # shellcheck disable=SC2046 # "wall cpu rc", split on purpose
  set -- $(timed "$work/$name.param" "$tools/gf-param" -q "$mesh" -o "$uv")
  param_s=$1 param_cpu=$2
  if [ "$3" != 0 ]; then
    echo "run-table1: gf-param failed on $name: $(head -n 1 "$work/$name.param.err")" >&2
    continue
  fi
  # shellcheck disable=SC2046 # "wall cpu rc", split on purpose
  set -- $(timed "$work/$name.dcm" "$tools/gf-param" -q --method conformal --no-fallback "$mesh" \
    -o "$work/$name.dcm.uv.obj")
  dcm_s=$1 dcm_cpu=$2 dcm_rc=$3
  # shellcheck disable=SC2046 # "wall cpu rc", split on purpose
  set -- $(timed "$work/$name.gimage" "$tools/gf-gimage" -q --no-error --size 257 "$uv" -o "$gi")
  gimage_s=$1 gimage_cpu=$2
  if [ "$3" != 0 ]; then
    echo "run-table1: gf-gimage failed on $name: $(head -n 1 "$work/$name.gimage.err")" >&2
    continue
  fi
  : >"$work/$name.field.runs"
  r=0
  while [ $r -lt "$repeat" ]; do
    timed "$work/$name.field" "$tools/gf-field" -q --json -j "$threads" -n "$n" "$gi" -o "$fi" \
      >>"$work/$name.field.runs"
    r=$((r + 1))
  done
  field_s=$(median "$work/$name.field.runs" 1)
  field_cpu=$(median "$work/$name.field.runs" 2)
  field_hits=$(sed -n 's/.*"hits": *\([0-9]*\).*/\1/p' "$work/$name.field.out" | head -n 1)
  # The last run's own figures: BVH + tracing seconds, and the tracing
  # threads' processor seconds (what compares with Embree's trace alone).
  field_compute=$(sed -n 's/.*"compute_seconds": *\([0-9.e+-]*\).*/\1/p' "$work/$name.field.out" | head -n 1)
  field_trace_cpu=$(sed -n 's/.*"trace_cpu_seconds": *\([0-9.e+-]*\).*/\1/p' "$work/$name.field.out" | head -n 1)
  # gf-pack of the last field, and the whole chain mesh -> .gfp (gf-field's
  # median run): the issue-15 goal is at most 2 s for 100K faces.
  pack_s=NA pack_cpu=NA
  if [ -x "$tools/gf-pack" ]; then
    # shellcheck disable=SC2046 # "wall cpu rc", split on purpose
    set -- $(timed "$work/$name.pack" "$tools/gf-pack" -q "$gi" "$fi" -o "$work/$name.gfp")
    [ "$3" = 0 ] && pack_s=$1 pack_cpu=$2
  fi
  chain=$(awk -v a="$param_s" -v b="$gimage_s" -v c="$field_s" -v d="$pack_s" \
    -v ac="$param_cpu" -v bc="$gimage_cpu" -v cc="$field_cpu" -v dc="$pack_cpu" 'BEGIN {
      if (d == "NA") print "NA,NA"; else printf "%.3f,%.3f\n", a + b + c + d, ac + bc + cc + dc }')
  embree_s=NA embree_cpu=NA embree_way=NA embree_hits=NA
  if [ -n "$embree" ]; then
    "$embree" -n "$n" -j "$threads" -r "$repeat" "$gi" >"$work/$name.embree.csv"
    line=$(sed -n 2p "$work/$name.embree.csv")
    embree_hits=$(echo "$line" | cut -d, -f6)
    embree_s=$(echo "$line" | cut -d, -f12)
    embree_way=$(echo "$line" | cut -d, -f13)
    embree_cpu=$(echo "$line" | cut -d, -f14)
  fi
  ratios=$(awk -v f="$field_s" -v fc="$field_cpu" -v e="$embree_s" -v ec="$embree_cpu" \
    -v p="$param_s" -v pc="$param_cpu" -v d="$dcm_s" -v dc="$dcm_cpu" 'BEGIN {
      r1 = (e == "NA" || e == 0) ? "NA" : sprintf("%.3f", f / e);
      r2 = (ec == "NA" || ec == 0) ? "NA" : sprintf("%.3f", fc / ec);
      r3 = d > 0 ? sprintf("%.3f", p / d) : "NA";
      r4 = dc > 0 ? sprintf("%.3f", pc / dc) : "NA";
      print r1 "," r2 "," r3 "," r4 }')
  echo "$name,$faces,$param_s,$param_cpu,$dcm_s,$dcm_cpu,$dcm_rc,$gimage_s,$gimage_cpu,$field_s,$field_cpu,$field_hits,$embree_s,$embree_cpu,$embree_way,$embree_hits,$ratios,$field_compute,$field_trace_cpu,$pack_s,$pack_cpu,$chain" >>"$csv"
done

echo "Table 1 (Li et al., EG 2006 short papers) beside gf, $(nproc 2>/dev/null || echo '?') cores, load $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo '?'):"
echo "  paper, per stage over its five rows: parameterization $paper_param s, geometry image $paper_gimage s, field $paper_field s"
echo "  gf: whole processes, wall seconds (processor seconds); field: n = $n, 257^2 image, -j $threads, median of $repeat"
echo "  anchors: CGAL DCM onto a square (gf-param -m conformal --no-fallback; rc != 0: it refused a flipped map);"
echo "           Embree 3 robust, -j $threads, the same chords, trace only (median of $repeat;"
echo "           hits-gf: Embree's hits minus gf-field's, of the same chords)"
awk -F, 'NR == 1 { printf "%-12s %6s | %15s %15s %6s | %13s | %15s %15s %8s | %7s %7s %9s\n",
                     "mesh", "faces", "gf-param", "CGAL DCM", "gf/DCM", "gf-gimage", "gf-field",
                     "Embree", "hits-gf", "fld/Emb", "(cpu)", "trace/Emb"; next }
         { printf "%-12s %6d | %6.2f (%6.2f) %6.2f (%6.2f)%s %6s | %5.2f (%5.2f) | %6.2f (%6.2f) %6.2f (%6.2f) %8s | %7s %7s %9s\n",
                  $1, $2, $3, $4, $5, $6, ($7 == 0 ? " " : "!"), $19, $8, $9, $10, $11, $13, $14,
                  ($16 == "NA" ? "NA" : sprintf("%+d", $16 - $12)), $17, $18,
                  ($14 == "NA" || $14 == 0 ? "NA" : sprintf("%.3f", $22 / $14)) }' "$csv"
echo "Per stage and the whole chain mesh -> .gfp (wall seconds, processor seconds; goal: chain <= 2 s per 100K faces):"
awk -F, 'function f(x) { return x == "NA" ? "   NA" : sprintf("%5.2f", x) }
         NR == 1 { printf "%-12s %6s | %13s %13s %13s %13s | %13s\n", "mesh", "faces", "gf-param",
                     "gf-gimage", "gf-field", "gf-pack", "chain"; next }
         { printf "%-12s %6d | %s (%s) %s (%s) %s (%s) %s (%s) | %s (%s)\n", $1, $2, f($3), f($4),
                  f($8), f($9), f($10), f($11), f($23), f($24), f($25), f($26) }' "$csv"
echo "(fld/Emb: gf-field's whole process over Embree's trace-only time, wall; (cpu): processor seconds;"
echo " trace/Emb: gf-field's tracing threads' processor seconds over Embree's, the tracing alone;"
echo " the goal is at most 0.5. The field step's cost depends on the 257^2 image (131,072 triangles), not the mesh.)"
echo "run-table1: $csv"
