# The core: mesh container, validation, topology, atomic files, errors.
gf_unit_test(test_mesh_core test_mesh_core.c)
gf_unit_test(test_atomic_file test_atomic_file.c)
gf_command_test(cmd_inspect cmd_inspect.sh)
gf_command_test(cmd_conventions cmd_conventions.sh)
gf_command_test(cmd_install cmd_install.sh)
gf_command_test(cmd_examples cmd_examples.sh)
