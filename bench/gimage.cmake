# gf-gimage: resampling time and error against N (bench/run-gimage.sh).
add_executable(bench_gimage ${CMAKE_CURRENT_SOURCE_DIR}/bench_gimage.c
                            ${PROJECT_SOURCE_DIR}/tests/test_gimage_meshes.c)
target_include_directories(bench_gimage PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_gimage PRIVATE gf_bench_support gf_internal m)
