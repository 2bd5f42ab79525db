# gf-gimage: geometry images (libgf/src/gimage_*.c, tools/gf-gimage).
gf_unit_test(test_gimage test_gimage.c test_gimage_meshes.c)
gf_unit_test(test_gimage_io test_gimage_io.c test_gimage_meshes.c)
if(TARGET gf-gimage)
  gf_command_test(cmd_gimage cmd_gimage.sh)
endif()
