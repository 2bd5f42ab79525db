# gf-pack and the runtime lookup: run time against error (bench/run-pack.sh).
add_executable(bench_pack ${CMAKE_CURRENT_SOURCE_DIR}/bench_pack.c)
target_link_libraries(bench_pack PRIVATE gf_bench_support gf_internal m)
