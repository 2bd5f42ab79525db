# Benchmarks: never run as tests. `make bench` builds them and runs every
# bench/run-*.sh, which leave tables, CSV files and plots in build/bench/.
# Each stage adds bench/<stage>.cmake (its programs) and bench/run-<stage>.sh.
add_library(gf_bench_support STATIC ${CMAKE_CURRENT_SOURCE_DIR}/bench_util.c
                                   ${PROJECT_SOURCE_DIR}/tests/support/synthetic.c
                                   ${PROJECT_SOURCE_DIR}/tests/support/test_support.c)
target_include_directories(gf_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                                  ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(gf_bench_support PUBLIC gf_internal m)
target_compile_definitions(gf_bench_support PUBLIC
  GF_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data" GF_TEST_BAD="${PROJECT_SOURCE_DIR}/tests/bad")

file(GLOB _bench_lists ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT _bench_lists)
foreach(f IN LISTS _bench_lists)
  include(${f})
endforeach()
