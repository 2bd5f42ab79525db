# gf-param's seam step option and its former name.
gf_command_test(cmd_param_seam_step cmd_param_seam_step.sh)
