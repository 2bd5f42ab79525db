# Mesh input and output: readers for every format, writers, the bad-input
# corpus in tests/bad (README.md there lists each case), and the Draco files
# make_drc encodes at test time (Debian ships no draco_encoder).
add_executable(make_drc make_drc.cpp)
target_link_libraries(make_drc PRIVATE draco::draco)
set(GF_DRC_DIR ${CMAKE_CURRENT_BINARY_DIR}/drc)
file(MAKE_DIRECTORY ${GF_DRC_DIR})
add_test(NAME make_drc COMMAND make_drc ${GF_DRC_DIR})
set_tests_properties(make_drc PROPERTIES FIXTURES_SETUP drc_files SKIP_RETURN_CODE 77)

gf_unit_test(test_mesh_io test_mesh_io.c)
target_compile_definitions(test_mesh_io PRIVATE GF_DRC_DIR="${GF_DRC_DIR}")
set_tests_properties(test_mesh_io PROPERTIES FIXTURES_REQUIRED drc_files)

gf_command_test(cmd_bad_input cmd_bad_input.sh)
