# The test suite: unit tests of libgf (tests/test_*.c, one executable each),
# command tests (tests/cmd_*.sh, run against the built commands), and each
# area's own list in tests/<area>.cmake. Everything the tests read is in the
# repository (tests/data, tests/bad) or made by the tests themselves.
#
# Exit status 77 is "skipped" for every test (SKIP_RETURN_CODE): a test, or
# a part of one, that needs a tool which is not installed says so and exits
# 77 (tests/support/cmdlib.sh skip_part/skip_all, test_support.h
# gf_test_skip). With GF_REQUIRE_ALL=1 in the environment (`make test` under
# CI=true) those skips are failures, and the Makefile fails on any test
# ctest reports as skipped.

set(GF_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(GF_TEST_BAD ${CMAKE_CURRENT_SOURCE_DIR}/bad)

add_library(gf_test_support STATIC support/test_support.c support/synthetic.c)
target_include_directories(gf_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(gf_test_support PUBLIC gf_internal m)
target_compile_definitions(gf_test_support PUBLIC
  GF_TEST_DATA="${GF_TEST_DATA}" GF_TEST_BAD="${GF_TEST_BAD}")

# gf_unit_test(NAME source.c [more sources...]): one ctest per executable.
function(gf_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE gf_test_support gf_internal Threads::Threads m)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endfunction()

# gf_command_test(NAME script.sh): a shell test that gets the build's bin
# folder, the test data folders and a scratch folder of its own.
function(gf_command_test name script)
  add_test(NAME ${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77
    ENVIRONMENT "GF_BIN=$<TARGET_FILE_DIR:gf-inspect>;GF_TEST_DATA=${GF_TEST_DATA};GF_TEST_BAD=${GF_TEST_BAD};GF_SRC=${PROJECT_SOURCE_DIR};GF_SCRATCH=${CMAKE_CURRENT_BINARY_DIR}/scratch/${name}")
endfunction()

file(GLOB _area_lists ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT _area_lists)
foreach(f IN LISTS _area_lists)
  include(${f})
endforeach()
