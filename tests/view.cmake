# gf-view: the scene parser and its transforms (unit test, no GL), and the
# command: usage, bad scenes, and GL snapshots against the exact reference
# renderer (cmd_view.sh; it builds its objects with the pipeline's commands
# and reports "skipped" when they are not all built).
gf_unit_test(test_view_scene test_view_scene.c ${PROJECT_SOURCE_DIR}/tools/gf-view/scene.c)
target_include_directories(test_view_scene PRIVATE ${PROJECT_SOURCE_DIR}/tools/gf-view)
if(TARGET gf-view)
  gf_command_test(cmd_view cmd_view.sh)
  # Mesa (llvmpipe, EGL, GLX) keeps allocations until exit that LeakSanitizer
  # would report in the sanitizer build: tests/lsan-mesa.supp names only
  # Mesa's and LLVM's libraries.
  set_property(TEST cmd_view APPEND PROPERTY ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-mesa.supp:print_suppressions=0")
  set_tests_properties(cmd_view PROPERTIES SKIP_RETURN_CODE 77)
endif()
