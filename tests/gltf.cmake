# glTF 2.0 input: files written by Debian's gltfpack and draco_transcoder
# from the test meshes at test time (tests/make_gltf.sh, the fixture), the
# unit test that reads them back against the OBJs along with hand-built and
# malformed files, and the command test (gf-inspect, tests/bad/gltf).
set(GF_GLTF_DIR ${CMAKE_CURRENT_BINARY_DIR}/gltf)
add_test(NAME make_gltf
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/make_gltf.sh ${GF_GLTF_DIR} ${GF_TEST_DATA})
set_tests_properties(make_gltf PROPERTIES FIXTURES_SETUP gltf_files SKIP_RETURN_CODE 77
  TIMEOUT 120)

gf_unit_test(test_gltf test_gltf.c)
target_compile_definitions(test_gltf PRIVATE GF_GLTF_DIR="${GF_GLTF_DIR}")
set_tests_properties(test_gltf PROPERTIES FIXTURES_REQUIRED gltf_files)

gf_command_test(cmd_gltf cmd_gltf.sh)
set_tests_properties(cmd_gltf PROPERTIES FIXTURES_REQUIRED gltf_files
  ENVIRONMENT_MODIFICATION "GF_GLTF_DIR=set:${GF_GLTF_DIR}")
