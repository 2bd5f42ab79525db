#!/bin/bash
# Every command's output, byte for byte, on the test meshes: the SHA-256 of
# each file the pipeline writes is held in tests/data/output-hashes.sha256.
# A refactor must leave them all unchanged; a change of output that is meant
# (a format revision, a better algorithm) updates the list on purpose:
#   GF_UPDATE_HASHES=1 ctest -R cmd_output_hashes   (then review the diff)
# Each output is also written with -j 1 and -j 2, which must agree.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_output_hashes
rm -rf ./* 2>/dev/null || true
need_tools gf-param gf-gimage gf-field gf-pack gf-inspect
bin=$GF_BIN
data=$GF_TEST_DATA
list=$GF_SRC/tests/data/output-hashes.sha256

# run NAME CMD...: CMD writes out/NAME at -j 1 and at -j 2 (the second into
# j2/NAME); both must succeed and agree.
run() {
  local name=$1
  shift
  local rc=0
  "$@" -j 1 -o "out/$name" >log.txt 2>&1 || rc=$?
  if [ "$rc" != 0 ]; then
    bad "$name: exit $rc: $(head -c 300 log.txt)"
    return
  fi
  "$@" -j 2 -o "j2/$name" >log.txt 2>&1 || rc=$?
  if [ "$rc" = 0 ] && cmp -s "out/$name" "j2/$name"; then ok; else
    bad "$name: -j 2 differs from -j 1 (exit $rc)"
  fi
}
mkdir -p out j2
# Meshes: genus 1 (Bob), a disk with 7 loops (the mask), 19 dirty parts
# (the spider's largest), a disk (the devil's head); methods and formats.
run bob-uv.obj "$bin/gf-param" -q "$data/genus-bob.obj"
run bob-conformal.obj "$bin/gf-param" -q -m conformal "$data/genus-bob.obj"
run mask-uv.ply "$bin/gf-param" -q -f ply --binary "$data/holes-face-mask.off"
run mask-tutte.obj "$bin/gf-param" -q -m tutte "$data/holes-face-mask.off"
run mask-lscm.obj "$bin/gf-param" -q -m lscm "$data/holes-face-mask.off"
run spider-uv.obj "$bin/gf-param" -q --largest "$data/dirty-spider.obj"
run devil-mv.obj "$bin/gf-param" -q -m mean-value "$data/disk-mannequin-devil.off"
run bob.exr "$bin/gf-gimage" -q --size 65 out/bob-uv.obj
run bob-zips.exr "$bin/gf-gimage" -q --size 33 --compression zips --no-normals out/bob-conformal.obj
run mask.exr "$bin/gf-gimage" -q --size 33 out/mask-uv.ply
run devil.exr "$bin/gf-gimage" -q --size 33 --no-error out/devil-mv.obj
run bob-f8.exr "$bin/gf-field" -q --n 8 out/bob.exr
run bob-band.exr "$bin/gf-field" -q --n 8 --rows 0:100 out/bob.exr
run mask-f6.exr "$bin/gf-field" -q --n 6 --compression zip out/mask.exr
run devil-f4.exr "$bin/gf-field" -q --n 4 --brute-force out/devil.exr
run bob.gfp "$bin/gf-pack" -q out/bob.exr out/bob-f8.exr
run bob-lossless.gfp "$bin/gf-pack" -q --lossless out/bob.exr out/bob-f8.exr
run mask-l0.gfp "$bin/gf-pack" -q -l 0 --no-normals out/mask.exr out/mask-f6.exr
run devil.gfp "$bin/gf-pack" -q -l 19 out/devil.exr out/devil-f4.exr
# What gf-inspect says of each (text and JSON), and two of its pictures.
for f in bob-uv.obj mask-uv.ply bob.exr bob-f8.exr bob.gfp mask-l0.gfp; do
  "$bin/gf-inspect" "out/$f" >"out/inspect-$f.txt" 2>&1 || bad "gf-inspect $f failed"
  "$bin/gf-inspect" --json "out/$f" >"out/inspect-$f.json" 2>&1 || bad "gf-inspect --json $f failed"
done
"$bin/gf-inspect" -q --png out/inspect-bob.png out/bob.exr >/dev/null || bad "gf-inspect --png image"
"$bin/gf-inspect" -q --png out/inspect-field.png --rows 0:64 out/bob-f8.exr >/dev/null || bad "gf-inspect --png field"
printf '0.1 0.2 3 0 0 -1\n0 0 0 1 0 0\n-3 0.1 0.05 1 0.01 0.02\n' >rays.txt
for mode in nearest linear refine; do
  "$bin/gf-inspect" --trace --lookup $mode out/bob.gfp <rays.txt >"out/trace-$mode.txt" 2>&1 ||
    bad "gf-inspect --trace --lookup $mode failed"
done

(cd out && sha256sum -- * | LC_ALL=C sort -k2) >now.sha256
if [ "${GF_UPDATE_HASHES:-0}" = 1 ]; then
  cp now.sha256 "$list"
  echo "cmd_output_hashes: wrote $list ($(wc -l <now.sha256) files)"
  ok
elif [ ! -f "$list" ]; then
  bad "$list is missing (run with GF_UPDATE_HASHES=1)"
else
  while read -r sum name; do
    want=$(awk -v n="$name" '$2 == n { print $1 }' "$list")
    if [ -z "$want" ]; then bad "$name: not in $list"
    elif [ "$want" = "$sum" ]; then ok
    else bad "$name: output changed (sha256 $sum, want $want)"
    fi
  done <now.sha256
  while read -r sum name; do
    grep -q " $name\$" now.sha256 || bad "$name: listed but not written"
  done <"$list"
fi
cmd_end
