# gf-field: seconds and million rays per second per image and n, writing
# time and size, beside the brute-force reference (bench/run-field.sh).
add_executable(bench_field ${CMAKE_CURRENT_SOURCE_DIR}/bench_field.c
                           ${PROJECT_SOURCE_DIR}/tests/test_field_util.c)
target_include_directories(bench_field PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_field PRIVATE gf_bench_support gf_internal m)
