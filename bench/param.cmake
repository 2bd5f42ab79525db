# gf-param: time, distortion and geometry-image error per mesh and method
# (bench/run-param.sh).
add_executable(bench_param ${CMAKE_CURRENT_SOURCE_DIR}/bench_param.c)
target_link_libraries(bench_param PRIVATE gf_bench_support gf m)
