# gf-pack, the .gfp format and the runtime lookup (gf/pack.h, gf/trace.h).
gf_unit_test(test_pack test_pack.c test_trace_util.c)
gf_unit_test(test_trace test_trace.c test_trace_util.c)
if(TARGET gf-pack)
  gf_command_test(cmd_pack cmd_pack.sh)
endif()
