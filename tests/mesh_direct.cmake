# The direct OBJ and PLY readers against the OpenMesh reference read they
# replaced (G1, issue 15): every mesh file the repository holds, bit for bit.
gf_unit_test(test_mesh_direct test_mesh_direct.c)
target_compile_definitions(test_mesh_direct PRIVATE GF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
