# Geometry-image and field files (OpenEXR): golden values and reader rules
# computed from formats/gimage.md and formats/field.md, and the bad-input
# corpus tests/bad/exr (made by tests/make_bad_exr.c, listed in its README).
gf_unit_test(test_exr_golden test_exr_golden.c)
# The corpus generator: run by hand (build/tests/make_bad_exr tests/bad/exr).
add_executable(make_bad_exr make_bad_exr.c)
target_link_libraries(make_bad_exr PRIVATE gf_internal m)
gf_unit_test(test_exr_bad test_exr_bad.c)
if(TARGET gf-inspect)
  gf_command_test(cmd_exr_bad cmd_exr_bad.sh)
endif()
