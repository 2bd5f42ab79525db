/* Shared plumbing of the gf commands (tool.h). */
#include "tool.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "gf/io.h"

static const char *program = "gf";

void (*tool_exit)(int status) = exit;

/* The operand array lives until the process ends; this keeps it reachable so
 * that an early `return` from main is not a leak (LeakSanitizer, valgrind). */
char **volatile tool_operand_storage; /* written only: see above */

static void on_signal(int sig) {
  gf_atomic_abort_all_signal_safe();
  signal(sig, SIG_DFL);
  raise(sig);
}

void tool_init(tool_args *args, const tool_info *info, int argc, char **argv) {
  memset(args, 0, sizeof *args);
  args->info = info;
  args->argc = argc;
  args->argv = argv;
  args->index = 1;
  args->progress = -1;
  args->operands = calloc((size_t)(argc > 0 ? argc : 1), sizeof(char *));
  tool_operand_storage = args->operands;
  if (!args->operands) {
    fprintf(stderr, "%s: out of memory\n", info->name);
    exit(TOOL_EXIT_FAILURE);
  }
  program = info->name;
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  sigaction(SIGHUP, &sa, NULL);
  sigaction(SIGPIPE, &sa, NULL);
}

static void print_help(const tool_info *info) {
  printf("Usage: %s %s\n%s\n", info->name, info->synopsis, info->summary);
  if (info->details)
    printf("\n%s\n", info->details);
  printf("\nOptions:\n");
  for (const tool_option *o = info->options; o->id; o++) {
    char left[64];
    int n = 0;
    if (o->short_name)
      n = snprintf(left, sizeof left, "-%c, --%s", o->short_name, o->name);
    else
      n = snprintf(left, sizeof left, "    --%s", o->name);
    if (o->arg && n > 0 && (size_t)n < sizeof left)
      snprintf(left + n, sizeof left - (size_t)n, " %s", o->arg);
    printf("  %-26s %s\n", left, o->help);
  }
  printf("\nExit status: 0 success, 1 failure (bad input data, I/O), 2 bad usage.\n");
}

/* "gf-x: message" on stderr, without the newline. */
static void vmessage(const char *fmt, va_list ap) {
  fprintf(stderr, "%s: ", program);
  vfprintf(stderr, fmt, ap);
}

void tool_usage_error(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vmessage(fmt, ap);
  fprintf(stderr, "\nTry '%s --help' for more information.\n", program);
  va_end(ap);
  tool_exit(TOOL_EXIT_USAGE);
  abort(); /* tool_exit must not return */
}

void tool_check_output(const tool_args *args, const char *forms) {
  if (!args->output)
    tool_usage_error("no output file (-o %s, or -o - for standard output)", forms);
  if (args->json && strcmp(args->output, "-") == 0)
    tool_usage_error("--json and -o - both want standard output");
}

const char *tool_input_name(const char *path) {
  return strcmp(path, "-") == 0 ? "standard input" : path;
}

static const tool_option *find_long(const tool_info *info, const char *name, size_t len) {
  const tool_option *hit = NULL;
  int matches = 0;
  for (const tool_option *o = info->options; o->id; o++) {
    if (strlen(o->name) == len && strncmp(o->name, name, len) == 0)
      return o;
    if (strncmp(o->name, name, len) == 0) {
      hit = o;
      matches++;
    }
  }
  /* Unambiguous prefixes are accepted, as getopt_long does. */
  return matches == 1 ? hit : NULL;
}

static const tool_option *find_short(const tool_info *info, char c) {
  for (const tool_option *o = info->options; o->id; o++)
    if (o->short_name == c)
      return o;
  return NULL;
}

static void handle_shared(tool_args *a, const tool_option *o, const char *value) {
  switch (o->id) {
  case OPT_HELP:
    print_help(a->info);
    tool_exit(TOOL_EXIT_OK);
    break;
  case OPT_VERSION:
    printf("%s %s\n", a->info->name, gf_version());
    tool_exit(TOOL_EXIT_OK);
    break;
  case OPT_QUIET: a->quiet = 1; break;
  case OPT_VERBOSE: a->verbose = 1; break;
  case OPT_OUTPUT: a->output = value; break;
  case OPT_JSON: a->json = 1; break;
  case OPT_THREADS: a->threads = (int)tool_parse_long("--threads", value, 1, 1024); break;
  case OPT_PROGRESS: a->progress = 1; break;
  case OPT_NO_PROGRESS: a->progress = 0; break;
  default: break;
  }
}

int tool_next_option(tool_args *a, const char **value) {
  *value = NULL;
  for (;;) {
    if (a->short_pos) {
      const char *arg = a->argv[a->index];
      char c = arg[a->short_pos];
      const tool_option *o = find_short(a->info, c);
      if (!o)
        tool_usage_error("invalid option -- '%c'", c);
      a->short_pos++;
      if (o->arg) {
        if (arg[a->short_pos]) {
          *value = arg + a->short_pos;
        } else if (a->index + 1 < a->argc) {
          *value = a->argv[++a->index];
        } else {
          tool_usage_error("option requires an argument -- '%c'", c);
        }
        a->short_pos = 0;
        a->index++;
      } else if (!arg[a->short_pos]) {
        a->short_pos = 0;
        a->index++;
      }
      handle_shared(a, o, *value);
      return o->id;
    }
    if (a->index >= a->argc)
      return 0;
    char *arg = a->argv[a->index];
    if (a->only_operands || arg[0] != '-' || strcmp(arg, "-") == 0) {
      a->operands[a->operand_count++] = arg;
      a->index++;
      continue;
    }
    if (strcmp(arg, "--") == 0) {
      a->only_operands = 1;
      a->index++;
      continue;
    }
    if (arg[1] == '-') {
      const char *name = arg + 2;
      const char *eq = strchr(name, '=');
      size_t len = eq ? (size_t)(eq - name) : strlen(name);
      const tool_option *o = find_long(a->info, name, len);
      if (!o)
        tool_usage_error("unrecognized option '--%.*s'", (int)len, name);
      a->index++;
      if (o->arg) {
        if (eq) {
          *value = eq + 1;
        } else if (a->index < a->argc) {
          *value = a->argv[a->index++];
        } else {
          tool_usage_error("option '--%s' requires an argument", o->name);
        }
      } else if (eq) {
        tool_usage_error("option '--%s' doesn't allow an argument", o->name);
      }
      handle_shared(a, o, *value);
      return o->id;
    }
    a->short_pos = 1;
  }
}

long tool_parse_long(const char *option, const char *value, long lo, long hi) {
  char *end = NULL;
  errno = 0;
  long v = strtol(value, &end, 10);
  if (!*value || *end || errno == ERANGE)
    tool_usage_error("%s: '%s' is not a whole number", option, value);
  if (v < lo || v > hi)
    tool_usage_error("%s: %ld is out of range [%ld, %ld]", option, v, lo, hi);
  return v;
}

double tool_parse_double(const char *option, const char *value, double lo, double hi) {
  char *end = NULL;
  errno = 0;
  double v = strtod(value, &end);
  if (!*value || *end || errno == ERANGE || !isfinite(v))
    tool_usage_error("%s: '%s' is not a number", option, value);
  if (v < lo || v > hi)
    tool_usage_error("%s: %g is out of range [%g, %g]", option, v, lo, hi);
  return v;
}

void tool_error(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vmessage(fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

int tool_fail(const gf_error *err) {
  tool_error("%s", err->message[0] ? err->message : gf_status_string(err->status));
  return err->status == GF_ERR_ARGUMENT ? TOOL_EXIT_USAGE : TOOL_EXIT_FAILURE;
}

void tool_note(const tool_args *args, const char *fmt, ...) {
  if (args->quiet)
    return;
  va_list ap;
  va_start(ap, fmt);
  vmessage(fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

double tool_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int tool_threads(const tool_args *args) {
  if (args->threads > 0)
    return args->threads;
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? (int)n : 1;
}

/* ---- Progress ---------------------------------------------------------- */

void tool_progress_begin(tool_progress *p, const tool_args *args, const char *label) {
  memset(p, 0, sizeof *p);
  p->label = label;
  p->last_percent = -1;
  if (args->progress == 1)
    p->enabled = 1;
  else if (args->progress == 0 || args->quiet)
    p->enabled = 0;
  else
    p->enabled = isatty(STDERR_FILENO);
}

void tool_progress_update(tool_progress *p, double fraction) {
  if (!p->enabled)
    return;
  int pct = (int)(fraction * 100.0);
  if (pct < 0)
    pct = 0;
  if (pct > 100)
    pct = 100;
  double now = tool_seconds();
  if (pct == p->last_percent || (now - p->last_shown < 0.1 && pct < 100))
    return;
  p->last_percent = pct;
  p->last_shown = now;
  fprintf(stderr, "\r%s: %s %3d%%", program, p->label, pct);
  fflush(stderr);
}

void tool_progress_end(tool_progress *p) {
  if (!p->enabled)
    return;
  if (p->last_percent >= 0)
    fprintf(stderr, "\r\033[K");
  fflush(stderr);
  p->enabled = 0;
}

void tool_progress_callback(void *user, double fraction) {
  tool_progress_update((tool_progress *)user, fraction);
}

/* ---- JSON ---------------------------------------------------------------- */

static void json_indent(tool_json *j) {
  if (!j->pretty)
    return;
  fputc('\n', j->fp);
  for (int i = 0; i < j->depth; i++)
    fputs("  ", j->fp);
}

static void json_value_prefix(tool_json *j) {
  if (j->after_key) {
    j->after_key = 0;
    return;
  }
  if (j->depth > 0) {
    if (!j->first[j->depth])
      fputc(',', j->fp);
    j->first[j->depth] = 0;
    json_indent(j);
  }
}

void json_begin(tool_json *j, FILE *fp, int pretty) {
  memset(j, 0, sizeof *j);
  j->fp = fp;
  j->pretty = pretty;
}

void json_end(tool_json *j) {
  fputc('\n', j->fp);
}

/* An object or array opens with `open` and closes with `close`; an empty one
 * closes on the same line. */
static void json_open(tool_json *j, char open) {
  json_value_prefix(j);
  fputc(open, j->fp);
  if (j->depth < 63)
    j->depth++;
  j->first[j->depth] = 1;
}

static void json_close(tool_json *j, char close) {
  int empty = j->first[j->depth];
  j->depth--;
  if (!empty)
    json_indent(j);
  fputc(close, j->fp);
}

void json_object_begin(tool_json *j) {
  json_open(j, '{');
}
void json_object_end(tool_json *j) {
  json_close(j, '}');
}
void json_array_begin(tool_json *j) {
  json_open(j, '[');
}
void json_array_end(tool_json *j) {
  json_close(j, ']');
}

static void json_raw_string(FILE *fp, const char *s) {
  fputc('"', fp);
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    switch (*p) {
    case '"': fputs("\\\"", fp); break;
    case '\\': fputs("\\\\", fp); break;
    case '\n': fputs("\\n", fp); break;
    case '\r': fputs("\\r", fp); break;
    case '\t': fputs("\\t", fp); break;
    default:
      if (*p < 0x20)
        fprintf(fp, "\\u%04x", *p);
      else
        fputc(*p, fp);
    }
  }
  fputc('"', fp);
}

void json_key(tool_json *j, const char *key) {
  json_value_prefix(j);
  json_raw_string(j->fp, key);
  fputs(j->pretty ? ": " : ":", j->fp);
  j->after_key = 1;
}

void json_string(tool_json *j, const char *s) {
  json_value_prefix(j);
  json_raw_string(j->fp, s ? s : "");
}

void json_int(tool_json *j, long long v) {
  json_value_prefix(j);
  fprintf(j->fp, "%lld", v);
}

void json_uint(tool_json *j, unsigned long long v) {
  json_value_prefix(j);
  fprintf(j->fp, "%llu", v);
}

static void print_double(FILE *fp, double v) {
  if (!isfinite(v)) {
    fputs("null", fp);
    return;
  }
  /* Shortest representation that reads back to the same double. */
  char buf[32];
  for (int prec = 6; prec <= 17; prec++) {
    snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (strtod(buf, NULL) == v)
      break;
  }
  fputs(buf, fp);
}

void json_double(tool_json *j, double v) {
  json_value_prefix(j);
  print_double(j->fp, v);
}

void json_bool(tool_json *j, int v) {
  json_value_prefix(j);
  fputs(v ? "true" : "false", j->fp);
}

void json_null(tool_json *j) {
  json_value_prefix(j);
  fputs("null", j->fp);
}

void json_doubles(tool_json *j, const double *v, int n) {
  json_value_prefix(j);
  fputc('[', j->fp);
  for (int i = 0; i < n; i++) {
    if (i)
      fputs(", ", j->fp);
    print_double(j->fp, v[i]);
  }
  fputc(']', j->fp);
}
