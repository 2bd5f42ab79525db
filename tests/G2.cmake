# The field RLE codec (libgf/src/field/field_rle.c) against OpenEXRCore's, byte for byte.
gf_unit_test(test_field_rle test_field_rle.c)
