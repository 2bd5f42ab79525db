# Session 4, helper A: the one reader of the seam layout (gf/param.h).
gf_unit_test(test_seam_reader test_seam_reader.c test_gimage_meshes.c)
