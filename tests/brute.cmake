# Issue 12: gf_field_build against two brute forces written in the test from
# formats/field.md alone (the binary32 definition, bit for bit, and binary64
# from first principles, within the rounding rules), on real meshes.
gf_unit_test(test_field_brute test_field_brute.c)
# The definition is binary32 arithmetic, each operation rounded: no fused
# multiply-adds.
set_source_files_properties(test_field_brute.c PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
