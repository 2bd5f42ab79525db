# gf-view: the scene parser and its transforms (unit test, no GL), and the
# command: usage, bad scenes, and GL snapshots against the exact reference
# renderer (cmd_view.sh; it builds its objects with the pipeline's commands
# and reports "skipped" when they are not all built).
gf_unit_test(test_view_scene test_view_scene.c ${PROJECT_SOURCE_DIR}/tools/gf-view/scene.c)
target_include_directories(test_view_scene PRIVATE ${PROJECT_SOURCE_DIR}/tools/gf-view)
if(TARGET gf-view)
  gf_command_test(cmd_view cmd_view.sh)
  # For the sanitizer build: Mesa (llvmpipe, EGL, GLX) may keep allocations
  # until exit, which tests/lsan-mesa.supp ignores (it names only the GL
  # driver's libraries and the loader); use_tls=0 because GCC 12's
  # LeakSanitizer crashes scanning the dynamic TLS llvmpipe leaves behind.
  set_property(TEST cmd_view APPEND PROPERTY ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-mesa.supp:print_suppressions=0:use_tls=0")
  # Under ASan on a loaded 2-core machine it has taken 330 s: room above the
  # default 600 s.
  set_tests_properties(cmd_view PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 1200)
endif()
