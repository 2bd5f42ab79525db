# gf-param (issue 3): the library's parameterization and the command.
gf_unit_test(test_param test_param.c)
gf_command_test(cmd_param cmd_param.sh)
