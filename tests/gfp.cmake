# The .gfp format against formats/gfp.md: golden files written from the spec,
# every "must", and the bad-input corpus tests/bad/gfp.
gf_unit_test(test_gfp_golden test_gfp_golden.c)
if(TARGET gf-inspect)
  gf_command_test(cmd_gfp_bad cmd_gfp_bad.sh)
endif()
