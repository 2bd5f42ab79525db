# Hardening (issue 8): numerical stress tests of the whole chain (scale and
# offset, degenerate input for gf-param, rays for the BVH and the tracer)
# and faults of the commands (kill -9 while writing, a full disk, a memory
# limit, valgrind when present).
gf_unit_test(test_stress_scale test_stress_scale.c)
gf_unit_test(test_stress_param test_stress_param.c)
gf_unit_test(test_stress_rays test_stress_rays.c test_trace_util.c)
if(TARGET gf-pack AND TARGET gf-field AND TARGET gf-gimage AND TARGET gf-param)
  gf_command_test(cmd_faults cmd_faults.sh)
endif()
