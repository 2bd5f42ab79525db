# Options no other command test covers, each checked by its effect:
# gf-inspect -f; gf-param --corners, --no-fallback, -f, -v, authalic and
# iterative-authalic; gf-gimage --no-color, --no-normals; --progress and
# --no-progress on gf-param, gf-gimage, gf-field and gf-pack.
gf_command_test(cmd_options cmd_options.sh)
