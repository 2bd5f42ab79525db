# Issue 14 (helper E): gf-field --target-error (tests/cmd_target.sh);
# gf-view --plan, fields only where the scene looks them up (cmd_plan.sh).
gf_command_test(cmd_target cmd_target.sh)
if(TARGET gf-view)
  gf_command_test(cmd_plan cmd_plan.sh)
  # As cmd_view (tests/view.cmake): Mesa's allocations kept until exit.
  set_property(TEST cmd_plan APPEND PROPERTY ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-mesa.supp:print_suppressions=0:use_tls=0")
endif()
