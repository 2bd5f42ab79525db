# The Embree anchor of gf-field (bench/bench_embree.c, bench/table1.sh):
# optional, bench-only. Debian: libembree-dev (Embree 3).
find_package(embree 3 CONFIG QUIET)
if(embree_FOUND)
  add_executable(bench_embree ${CMAKE_CURRENT_SOURCE_DIR}/bench_embree.c)
  target_link_libraries(bench_embree PRIVATE gf_bench_support gf embree Threads::Threads m)
  message(STATUS "bench: Embree ${embree_VERSION} found: bench_embree (the gf-field anchor)")
else()
  message(STATUS "bench: no Embree 3 (libembree-dev): bench/table1.sh runs without its anchor")
endif()
