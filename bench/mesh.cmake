# Mesh reading: MB/s of the direct OBJ and PLY readers beside the OpenMesh
# reference read (bench/run-mesh.sh).
add_executable(bench_mesh ${CMAKE_CURRENT_SOURCE_DIR}/bench_mesh.c)
target_link_libraries(bench_mesh PRIVATE gf_bench_support m)
