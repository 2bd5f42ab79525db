/* libFuzzer target: the shared option parser. The input is split at NUL
 * bytes into argv; --help, --version and usage errors leave through
 * tool_exit, which jumps back here instead of ending the process. */
#include <setjmp.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tool.h"

static jmp_buf escape;

static void no_exit(int status) { longjmp(escape, status + 1); }

static const tool_option options[] = {
    TOOL_OPT_HELP, TOOL_OPT_VERSION, TOOL_OPT_QUIET, TOOL_OPT_OUTPUT("output"),
    TOOL_OPT_JSON("json"), TOOL_OPT_THREADS, TOOL_OPT_PROGRESS,
    {100, 'n', "n", "N", "a number"}, {101, 0, "rows", "A:B", "rows"},
    {102, 'x', "flag", NULL, "a flag"}, {0, 0, NULL, NULL, NULL}};
static const tool_info info = {"gf-fuzz", "[OPTIONS] FILE...", "fuzz", NULL, options};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size > 4096) return 0;
  char *buf = malloc(size + 1);
  if (!buf) return 0;
  memcpy(buf, data, size);
  buf[size] = 0;
  char *argv[256];
  int argc = 0;
  argv[argc++] = "gf-fuzz";
  for (size_t i = 0; i <= size && argc < 255;) {
    argv[argc++] = buf + i;
    i += strlen(buf + i) + 1;
  }
  argv[argc] = NULL;
  tool_exit = no_exit;
  static tool_args args; /* static: survives the longjmp */
  FILE *devnull = fopen("/dev/null", "w");
  FILE *saved_out = stdout, *saved_err = stderr;
  if (devnull) stdout = stderr = devnull;
  if (setjmp(escape) == 0) {
    tool_init(&args, &info, argc, argv);
    const char *value;
    int id;
    while ((id = tool_next_option(&args, &value)))
      if (id == 100) tool_parse_long("--n", value, 1, 64);
  }
  stdout = saved_out;
  stderr = saved_err;
  if (devnull) fclose(devnull);
  free(args.operands);
  args.operands = NULL;
  free(buf);
  return 0;
}
