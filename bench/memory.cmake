# bench/run-memory.sh (issue 14: scene memory against a BVH's) drives the
# commands themselves; bench_memory only makes sure they are built.
add_custom_target(bench_memory)
foreach(_t gf-view gf-param gf-gimage gf-field gf-pack gf-inspect)
  if(TARGET ${_t})
    add_dependencies(bench_memory ${_t})
  endif()
endforeach()
