# gf-view's `lookup bvh` (the exact BVH shader): against the exact reference,
# its memory report and bad input (cmd_bvh_view.sh). Helper F2, issue 16.
if(TARGET gf-view)
  gf_command_test(cmd_bvh_view cmd_bvh_view.sh)
  # As cmd_view (tests/view.cmake): Mesa's allocations kept until exit.
  set_property(TEST cmd_bvh_view APPEND PROPERTY ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-mesa.supp:print_suppressions=0:use_tls=0")
endif()
