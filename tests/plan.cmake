# Issue 14 (helper E): gf-field --target-error (tests/cmd_target.sh).
gf_command_test(cmd_target cmd_target.sh)
