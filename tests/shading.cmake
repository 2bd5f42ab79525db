# gf-view's shading: environment (sky, EXR map), metals, highlights,
# textures, shadows and supersampling against the exact reference, and bad
# image files (cmd_shading.sh; tests/make_exr.py writes its images).
if(TARGET gf-view)
  gf_command_test(cmd_shading cmd_shading.sh)
  # As cmd_view (view.cmake): Mesa's allocations kept until exit.
  set_property(TEST cmd_shading APPEND PROPERTY ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-mesa.supp:print_suppressions=0:use_tls=0")
  set_tests_properties(cmd_shading PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
# The shading words of the scene format and image.c's sky, map and texture
# lookups (no GL): unit test.
gf_unit_test(test_view_shading test_view_shading.c ${PROJECT_SOURCE_DIR}/tools/gf-view/scene.c
  ${PROJECT_SOURCE_DIR}/tools/gf-view/image.c)
target_include_directories(test_view_shading PRIVATE ${PROJECT_SOURCE_DIR}/tools/gf-view)
target_link_libraries(test_view_shading PRIVATE OpenEXR::OpenEXRCore)
