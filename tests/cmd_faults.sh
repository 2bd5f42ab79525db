#!/bin/bash
# Faults (issue 8) for every command that writes a file (gf-param, gf-gimage,
# gf-field, gf-pack), and gf-inspect and gf-view where they read:
#  - kill -9 while the output is being written (the moment an fd into the
#    output folder appears, and a few milliseconds after) leaves the
#    previous output byte for byte and no temporary file in the folder;
#  - a full disk (a 64 KiB tmpfs; skipped with a message where mount is not
#    permitted) and a file-size limit (ulimit -f, EFBIG) give a one-line
#    error naming the file and its cause, exit 1 and no partial file;
#  - a memory limit (ulimit -v) gives a one-line "out of memory" error and
#    exit 1, not a crash, wherever the allocation fails: reading, the solvers
#    of gf-param (ours and CGAL's), building, compressing, gf-view's loading
#    (skipped in sanitizer builds, whose shadow memory needs the address
#    space);
#  - valgrind memcheck, when installed (and not a sanitizer build), is clean
#    on one small run of each command (two at a time).
# `make valgrind` runs memcheck over the unit tests and a whole pipeline.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_faults
rm -rf ./* 2>/dev/null || true
bin=$GF_BIN
skip=0
note() { echo "cmd_faults: $*"; }
need_tools gf-param gf-gimage gf-field gf-pack gf-inspect
sanitized=0
if ldd "$bin/gf-param" 2>/dev/null | grep -q -E 'libasan|libubsan' ||
  nm -D "$bin/gf-param" 2>/dev/null | grep -q __asan_init; then
  sanitized=1
fi

# Inputs: height-field grids of 120 x 120 (29K faces: a multi-megabyte OBJ to
# write), 40 x 40 (an output over 64 KiB, quickly) and 8 x 8; their uv meshes,
# geometry images and fields.
mkdir -p in
python3 - <<'PY'
import math
for name, k in (("big", 121), ("medium", 41), ("small", 9)):
    with open("in/%s.obj" % name, "w") as f:
        for j in range(k):
            for i in range(k):
                x, y = i / (k - 1), j / (k - 1)
                f.write("v %.6f %.6f %.6f\n" % (x, y, 0.2 * math.sin(3 * x) * math.cos(2 * y)))
        for j in range(k - 1):
            for i in range(k - 1):
                a = j * k + i + 1
                f.write("f %d %d %d\nf %d %d %d\n" % (a, a + 1, a + k + 1, a, a + k + 1, a + k))
PY
"$bin/gf-param" -q in/small.obj -o in/small-uv.obj
"$bin/gf-param" -q in/big.obj -o in/big-uv.obj
"$bin/gf-gimage" -q --no-error --size 65 in/small-uv.obj -o in/g65.exr
"$bin/gf-gimage" -q --no-error --size 9 in/small-uv.obj -o in/g9.exr
"$bin/gf-field" -q --n 16 in/g65.exr -o in/f16.exr
"$bin/gf-field" -q --n 12 in/g65.exr -o in/f12.exr
"$bin/gf-field" -q --n 6 in/g65.exr -o in/f6.exr
"$bin/gf-field" -q --n 2 in/g9.exr -o in/f2.exr
"$bin/gf-pack" -q in/g65.exr in/f16.exr -o in/p16.gfp
"$bin/gf-pack" -q in/g9.exr in/f2.exr -o in/p2.gfp

# The commands, each writing OUT: size "big" from a slow-enough input (kill),
# "big1" the same with other options (a different previous output),
# "medium" an output over 64 KiB made quickly (full disk). cmd_of sets the
# array CMD, so that a command started with & is the command itself ($! its
# pid).
cmd_of() { # NAME OUT SIZE
  case $1:$3 in
    param:big) CMD=("$bin/gf-param" -q in/big.obj -o "$2") ;;
    param:big1) CMD=("$bin/gf-param" -q in/big.obj -o "$2" -m mean-value) ;;
    param:medium) CMD=("$bin/gf-param" -q in/medium.obj -o "$2") ;;
    gimage:big) CMD=("$bin/gf-gimage" -q --no-error --compression none --size 513 in/big-uv.obj -o "$2") ;;
    gimage:big1) CMD=("$bin/gf-gimage" -q --no-error --compression none --size 257 in/big-uv.obj -o "$2") ;;
    gimage:medium) CMD=("$bin/gf-gimage" -q --no-error --compression none --size 65 in/small-uv.obj -o "$2") ;;
    field:big) CMD=("$bin/gf-field" -q --n 12 --compression none in/g65.exr -o "$2") ;;
    field:big1) CMD=("$bin/gf-field" -q --n 10 --compression none in/g65.exr -o "$2") ;;
    field:medium) CMD=("$bin/gf-field" -q --n 6 --compression none in/g65.exr -o "$2") ;;
    pack:big) CMD=("$bin/gf-pack" -q in/g65.exr in/f12.exr -o "$2" -l 1) ;;
    pack:big1) CMD=("$bin/gf-pack" -q in/g65.exr in/f12.exr -o "$2" --lossless) ;;
    pack:medium) CMD=("$bin/gf-pack" -q in/g65.exr in/f6.exr -o "$2" -l 1) ;;
  esac
}
ext_of() { case $1 in param) echo obj ;; pack) echo gfp ;; *) echo exr ;; esac; }

# ---- kill -9 while writing ---------------------------------------------------
# One Python process per run starts the command, polls its fds every 0.2 ms
# until one points into DIR (the temporary output: O_TMPFILE leaves no name
# to see), sleeps DELAY and kills it with SIGKILL. It prints "written" when
# the command ended before that (then the new output must be complete).
kill_during_write() { # DIR DELAY (runs CMD)
  python3 - "$1" "$2" "${CMD[@]}" <<'PY'
import os, signal, subprocess, sys, time
folder, delay, cmd = sys.argv[1] + "/", float(sys.argv[2]), sys.argv[3:]
p = subprocess.Popen(cmd)
fds = "/proc/%d/fd" % p.pid
seen = False
while p.poll() is None and not seen:
    try:
        for fd in os.listdir(fds):
            if os.readlink(os.path.join(fds, fd)).startswith(folder):
                seen = True
                break
    except OSError:
        pass  # the command is exiting, or closed that fd meanwhile
    if not seen:
        time.sleep(0.0002)
if seen:
    time.sleep(delay)
    p.send_signal(signal.SIGKILL)
p.wait()
if not seen:
    print("written")
PY
}

# kill_runs NAME: the runs of one command, in its own folder; each verdict a
# line of kill-NAME.res ("ok", "killed" or a failure), so that two commands
# can run at a time.
delays="0 0 0.002 0.005 0.01"
[ "$sanitized" = 0 ] || delays="0 0.002 0.01" # slower binaries: fewer runs
kill_runs() {
  local c=$1 e d delay r left
  e=$(ext_of "$c")
  d=$PWD/kill-$c
  mkdir -p "$d"
  cmd_of "$c" "$d/out.$e" big1
  "${CMD[@]}"
  cp "$d/out.$e" prev.$c
  for delay in $delays; do
    echo run
    cmd_of "$c" "$d/out.$e" big
    r=$(kill_during_write "$d" "$delay")
    left=$(ls -A "$d")
    if [ "$left" != "out.$e" ]; then
      echo "$c killed after ${delay}s: the folder holds: $left"
      rm -f "$d"/.??* 2>/dev/null || true
    else
      echo ok
    fi
    if [ "$r" = written ]; then
      # Finished before the kill: the output must be the new one, whole.
      if "$bin/gf-inspect" -q "$d/out.$e" >/dev/null 2>&1; then echo ok; else echo "$c: finished output unreadable"; fi
      cp "$d/out.$e" prev.$c
    elif cmp -s "$d/out.$e" prev.$c; then
      echo ok
      echo killed
    else
      # The kill came after the rename: the file must then be the new output, whole.
      if "$bin/gf-inspect" -q "$d/out.$e" >/dev/null 2>&1; then echo ok; else echo "$c killed after ${delay}s: out.$e is neither the previous nor a whole new output"; fi
      cp "$d/out.$e" prev.$c
    fi
  done >kill-$c.res
}
(kill_runs param && kill_runs field) &
lane=$!
kill_runs gimage
kill_runs pack
wait "$lane" || true
killed=0
runs=0
for c in param gimage field pack; do
  while read -r line; do
    case $line in
      ok) ok ;;
      run) runs=$((runs + 1)) ;;
      killed) killed=$((killed + 1)) ;;
      *) bad "$line" ;;
    esac
  done <kill-$c.res
done
note "kill -9 during the write: $killed of $runs runs killed with the previous output intact"
if [ "$runs" -ge 12 ] && [ $((killed * 10)) -ge $((runs * 3)) ]; then ok; else bad "only $killed of $runs runs were killed during the write (expected most)"; fi

# ---- a full disk ---------------------------------------------------------------
check_full() { # LABEL DIR CAUSE: runs every command into DIR, expects exit 1, one line naming the file and CAUSE, nothing left
  local label=$1 dir=$2 cause=$3 c e rc
  for c in param gimage field pack; do
    e=$(ext_of "$c")
    rc=0
    cmd_of "$c" "$dir/out.$e" medium
    "${CMD[@]}" >out.txt 2>err.txt || rc=$?
    if [ "$rc" = 1 ]; then ok; else bad "$label: gf-$c exit $rc, expected 1 ($(head -c 200 err.txt))"; fi
    if [ "$(wc -l <err.txt)" = 1 ] && grep -q "^gf-$c: $dir/out.$e: .*$cause" err.txt; then
      ok
    else
      bad "$label: gf-$c message (want the file and '$cause'): $(head -c 300 err.txt)"
    fi
    if [ -z "$(ls -A "$dir")" ]; then ok; else bad "$label: gf-$c left: $(ls -A "$dir")"; fi
  done
}
mkdir -p full
if mount -t tmpfs -o size=64k tmpfs full 2>/dev/null; then
  check_full "full tmpfs" "$PWD/full" "No space left on device"
  umount full || true
else
  note "mount -t tmpfs not permitted here: full-disk test skipped (the file-size limit below still runs)"
  skip=$((skip + 1))
fi
# A file-size limit of 64 KiB: write() fails with EFBIG (SIGXFSZ ignored).
mkdir -p fsize
(
  trap '' XFSZ
  ulimit -f 64
  check_full "ulimit -f 64" "$PWD/fsize" "File too large"
  echo "$pass $fail $known" >fsize.counts
)
read -r pass fail known <fsize.counts

# ---- a memory limit ------------------------------------------------------------
# mem_case KB LABEL CMD...: under ulimit -v KB, exit 1, one line
# "gf-x: FILE: ... out of memory ..." naming a file, nothing left in mem/.
# mem_known="PATTERN|WHY": a message matching PATTERN is a known failure.
mem_known=
mem_case() {
  local kb=$1 label=$2 rc=0 want="^gf-[a-z]*: [^ ]*: .*out of memory"
  shift 2
  (ulimit -v "$kb" && exec "$@") >out.txt 2>err.txt || rc=$?
  if [ "$rc" = 127 ] && grep -q "error while loading shared libraries" err.txt; then
    # A machine whose libraries alone need more: the limit says nothing here.
    note "memory limit, $label: $kb KB is too little to load the libraries; skipped"
    skip=$((skip + 1))
    return
  fi
  if [ "$rc" = 1 ]; then ok; else bad "memory limit, $label: exit $rc, expected 1 ($(head -c 300 err.txt))"; fi
  if [ "$(wc -l <err.txt)" = 1 ] && grep -q "$want" err.txt; then
    ok
  elif [ -n "$mem_known" ] && grep -q "${mem_known%%|*}" err.txt; then
    known "memory limit, $label: ${mem_known#*|}: $(head -c 300 err.txt)"
  else
    bad "memory limit, $label: message: $(head -c 300 err.txt)"
  fi
  if [ -z "$(ls -A mem)" ]; then ok; else bad "memory limit, $label: left $(ls -A mem)"; fi
}
if [ "$sanitized" = 0 ]; then
  mkdir -p mem
  # 180K faces: the limits stop gf-param at different allocations, among
  # them Eigen's factorization and CGAL's parameterization.
  python3 -c "
k = 301
with open('in/huge.obj', 'w') as f:
    f.write(''.join('v %d %d %d\\n' % (i, j, (i * j) % 7) for j in range(k) for i in range(k)))
    f.write(''.join('f %d %d %d\\nf %d %d %d\\n' % (a, a + 1, a + k + 1, a, a + k + 1, a + k)
                    for a in (j * k + i + 1 for j in range(k - 1) for i in range(k - 1))))
"
  for kb in 60000 100000; do
    mem_case $kb "gf-param on 180K faces, $kb KB" "$bin/gf-param" -q in/huge.obj -o mem/p.obj
  done
  mem_case 100000 "gf-param -m conformal on 180K faces" \
    "$bin/gf-param" -q -m conformal --augment 0 in/huge.obj -o mem/p.obj
  if grep -q "CGAL" err.txt; then note "the CGAL solve ran out of memory"; fi
  mem_case 409600 "gf-gimage --size 8192" "$bin/gf-gimage" -q --no-error --size 8192 in/small-uv.obj -o mem/g.exr
  mem_case 120000 "gf-gimage --size 2049" "$bin/gf-gimage" -q --no-error --size 2049 in/small-uv.obj -o mem/g.exr
  mem_case 409600 "gf-field --n 40 (a 737 MB table)" "$bin/gf-field" -q --n 40 in/g9.exr -o mem/f.exr
  for kb in 30000 60000 120000; do
    mem_case $kb "gf-pack, $kb KB" "$bin/gf-pack" -q in/g65.exr in/f16.exr -o mem/o.gfp
  done
  mem_case 30000 "gf-inspect on a field" "$bin/gf-inspect" -q in/f16.exr
  mem_case 30000 "gf-inspect on a .gfp" "$bin/gf-inspect" -q in/p16.gfp
  mem_case 40000 "gf-inspect on 180K faces" "$bin/gf-inspect" -q in/huge.obj
  # gf-view (where a headless GL runs): loading the .gfp, starting EGL.
  printf 'gf-scene 1\ncamera eye 0 0 4 target 0 0 0\nobject a gfp %s\ninstance a\n' "$PWD/in/p16.gfp" >mem.scene
  if [ -x "$bin/gf-view" ] && "$bin/gf-view" -q mem.scene --size 16x16 --snapshot view.png >/dev/null 2>&1; then
    mem_case 25000 "gf-view loading" "$bin/gf-view" -q mem.scene --size 16x16 --snapshot mem/v.png
    # Between loading and the GL, the EGL driver fails to load; later (about
    # 300 MB) llvmpipe crashes compiling a shader, in Mesa: not tested here.
    mem_known="cannot open an EGL display|the EGL driver's dlopen fails: two lines, no word of memory (tools/gf-view)" \
      mem_case 60000 "gf-view starting EGL" "$bin/gf-view" -q mem.scene --size 16x16 --snapshot mem/v.png
  else
    note "gf-view cannot render headless here: its memory limit is skipped"
    skip=$((skip + 1))
  fi
else
  note "sanitizer build: the ulimit -v test is skipped"
  skip=$((skip + 1))
fi

# ---- valgrind ------------------------------------------------------------------
# Each case writes its verdict to vg-NAME.res; two lanes run at a time.
vg() { # NAME EXPECTED-STATUS CMD... (stdin from vg-NAME.in when it exists)
  local name=$1 want=$2 rc=0 input=/dev/null
  shift 2
  [ ! -e "vg-$name.in" ] || input=vg-$name.in
  valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
    --log-file="vg-$name.log" "$@" <"$input" >"vg-$name.out" 2>"vg-$name.err" || rc=$?
  if [ "$rc" = "$want" ] && [ ! -s "vg-$name.log" ]; then
    echo ok
  else
    echo "valgrind, $name: exit $rc (want $want): $(head -c 600 "vg-$name.log")"
  fi >"vg-$name.res"
}
if command -v valgrind >/dev/null 2>&1 && [ "$sanitized" = 0 ]; then
  mkdir -p vg
  head -c 100 in/p2.gfp >vg/trunc.gfp
  printf '0.1 0.2 5 0 0 -1\n0 0 5 0 0 1\n' >vg-trace.in
  (
    vg gf-param 0 "$bin/gf-param" -q -j 1 in/small.obj -o vg/p.obj
    vg gf-field 0 "$bin/gf-field" -q -j 1 --n 2 in/g9.exr -o vg/f.exr
    # Each kind of file, then a truncated one (exit 1): the error path
    # frees what it took too.
    vg gf-inspect 1 "$bin/gf-inspect" --json in/small-uv.obj in/g9.exr in/f2.exr in/p2.gfp vg/trunc.gfp
  ) &
  lane=$!
  vg gf-gimage 0 "$bin/gf-gimage" -q -j 1 --size 9 in/small-uv.obj -o vg/g.exr
  vg gf-pack 0 "$bin/gf-pack" -q -j 1 in/g9.exr in/f2.exr -o vg/o.gfp
  vg trace 0 "$bin/gf-inspect" in/p2.gfp --trace
  wait "$lane" || true
  for r in vg-*.res; do
    if [ "$(cat "$r")" = ok ]; then ok; else bad "$(cat "$r")"; fi
  done
  [ "$(ls vg-*.res | wc -l)" = 6 ] && ok || bad "valgrind: $(ls vg-*.res | wc -l) of 6 cases answered"
else
  note "valgrind not installed or a sanitizer build: memcheck skipped"
  skip=$((skip + 1))
fi

echo "cmd_faults: $pass passed, $fail failed ($known known, reported; $skip parts skipped)"
[ "$fail" = 0 ]
