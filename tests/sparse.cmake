# The sparse field and the .gfp without a field (formats/gfp.md 1.2): sparse
# and dense tables give the same hits, a corrupt tile index is refused, a
# field-less pack reads and refuses lookups.
gf_unit_test(test_sparse test_sparse.c test_trace_util.c)
