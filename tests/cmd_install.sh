#!/bin/bash
# The installed library works both ways a user would build against it:
# pkg-config (gf.pc) and CMake (find_package(gf) -> gf::gf). The program
# reads a mesh and prints its genus through the public API only.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_install
rm -rf prefix app-pc app-cmake
build_dir=$(cd "$GF_BIN/.." && pwd)
cmake --install "$build_dir" --prefix "$PWD/prefix" >install.log 2>&1 && ok || { bad "cmake --install"; cat install.log >&2; }
for f in include/gf/gf.h include/gf/mesh.h lib/pkgconfig/gf.pc lib/cmake/gf/gfConfig.cmake \
         bin/gf-inspect share/man/man1/gf-inspect.1; do
  [ -e "prefix/$f" ] && ok || bad "not installed: $f"
done
ls prefix/lib/libgf.so* >/dev/null 2>&1 && ok || bad "libgf.so not installed"

# A sanitized libgf needs a sanitized program (the ASan runtime must come first).
san=""
grep -q '^GF_SANITIZE:BOOL=ON' "$build_dir/CMakeCache.txt" && san="-fsanitize=address,undefined"
mkdir -p app-pc app-cmake
cat >app.c <<'C'
#include <stdio.h>
#include <gf/gf.h>
int main(int argc, char **argv) {
  gf_error err;
  gf_mesh *m;
  gf_topology *t;
  if (argc < 2 || gf_mesh_read(argv[1], NULL, &m, &err) != GF_OK) {
    fprintf(stderr, "%s\n", argc < 2 ? "usage" : err.message);
    return 1;
  }
  if (gf_mesh_topology(m, &t, &err) != GF_OK) return 1;
  printf("gf %s genus %ld faces %zu\n", gf_version(), t->genus, m->face_count);
  gf_topology_free(t);
  gf_mesh_free(m);
  return 0;
}
C
export PKG_CONFIG_PATH="$PWD/prefix/lib/pkgconfig"
# shellcheck disable=SC2046
cc -std=c11 -Wall $san -o app-pc/app app.c $(pkg-config --cflags --libs gf) -Wl,-rpath,"$PWD/prefix/lib" && ok || bad "build with pkg-config"
out=$(./app-pc/app "$GF_TEST_DATA/genus-bob.obj") && [ "$out" = "gf $(cat "$GF_SRC/VERSION") genus 1 faces 10688" ] && ok || bad "pkg-config app: $out"

cp app.c app-cmake/
cat >app-cmake/CMakeLists.txt <<'CM'
cmake_minimum_required(VERSION 3.20)
project(app C)
find_package(gf REQUIRED)
add_executable(app app.c)
target_link_libraries(app PRIVATE gf::gf)
CM
cmake -S app-cmake -B app-cmake/build -DCMAKE_PREFIX_PATH="$PWD/prefix" -DCMAKE_C_FLAGS="$san" >cmake.log 2>&1 &&
  cmake --build app-cmake/build >>cmake.log 2>&1 && ok || { bad "build with find_package(gf)"; cat cmake.log >&2; }
out=$(./app-cmake/build/app "$GF_TEST_DATA/genus-bob.obj") && [ "$out" = "gf $(cat "$GF_SRC/VERSION") genus 1 faces 10688" ] && ok || bad "cmake app: $out"
# The installed command runs from the prefix.
prefix/bin/gf-inspect --version >/dev/null && ok || bad "installed gf-inspect runs"
cmd_end
