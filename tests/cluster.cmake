# Field builds and asset farms on real engines (examples/field-tiles): a
# single-node Slurm (slurm-wlm, munge) started by the test itself, GNU
# parallel, make -j; the merge's refusals. The Slurm tests need root (they
# exit 77, skipped, otherwise).
if(TARGET gf-field)
  gf_command_test(cmd_field_merge cmd_field_merge.sh)
  gf_command_test(cmd_cluster_slurm cmd_cluster_slurm.sh)
  gf_command_test(cmd_cluster_parallel cmd_cluster_parallel.sh)
  set_tests_properties(cmd_cluster_slurm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
if(TARGET gf-pack)
  gf_command_test(cmd_asset_farm cmd_asset_farm.sh)
  set_tests_properties(cmd_asset_farm PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
