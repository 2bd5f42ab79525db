# gf-field: the geometry field (libgf/src/{ray_triangle,bvh,field_build,field_io}.c,
# tools/gf-field, tools/gf-inspect/inspect_field.c).
gf_unit_test(test_field test_field.c test_field_util.c)
gf_unit_test(test_field_watertight test_field_watertight.c test_field_util.c)
gf_unit_test(test_field_io test_field_io.c test_field_util.c)
if(TARGET gf-field)
  gf_command_test(cmd_field cmd_field.sh)
endif()
