# Byte-identical outputs: the SHA-256 of every command's output on the test
# meshes (tests/data/output-hashes.sha256), at -j 1 and -j 2.
if(TARGET gf-pack AND TARGET gf-inspect)
  gf_command_test(cmd_output_hashes cmd_output_hashes.sh)
endif()
