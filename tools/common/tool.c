/* Shared plumbing of the gf commands (tool.h). */
#include "tool.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "gf/io.h"

static const char *program = "gf";
static const char *stdout_owner; /* what claimed standard output, or NULL */
static const char *stdin_owner;  /* what claimed standard input, or NULL */
static char stdin_copies[4][32]; /* paths made by tool_stdin_file/tool_bytes_file */
static int stdin_copy_count;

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
  stdout_owner = stdin_owner = NULL;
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
  printf("\nStreams: '-' names standard input or standard output wherever a file is read or\n"
         "written. Standard output carries one stream (the data, --json, or a picture): asking\n"
         "for two is bad usage, and a text summary moves to standard error. Binary data is\n"
         "never written to a terminal. Outputs are checked before any work (folder, name).\n"
         "-q prints only errors; -v adds detail (timings, sizes) on standard error.\n");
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

void tool_check_output_ext(const tool_args *args, const char *forms, const char *exts, int binary) {
  if (!args->output)
    tool_usage_error("no output file (-o %s, or -o - for standard output)", forms);
  tool_check_output_path("-o", args->output, exts, binary);
}

void tool_check_output(const tool_args *args, const char *forms) {
  tool_check_output_ext(args, forms, NULL, 1);
}

/* ---- Streams and outputs -------------------------------------------------- */


void tool_claim_stdout(const char *what) {
  if (stdout_owner)
    tool_usage_error("%s and %s both want standard output", stdout_owner, what);
  stdout_owner = what;
}

const char *tool_stdout_owner(void) {
  return stdout_owner;
}

FILE *tool_text_stream(void) {
  return stdout_owner ? stderr : stdout;
}

void tool_claim_stdin(const char *what) {
  if (stdin_owner)
    tool_usage_error("%s and %s both want standard input (it can be read only once)",
                     stdin_owner, what);
  stdin_owner = what;
}

/* ".obj, .ply or .glb" from "obj|ply|glb". */
static void list_extensions(const char *exts, char *out, size_t cap) {
  size_t used = 0;
  out[0] = 0;
  const char *p = exts;
  while (*p && used + 8 < cap) {
    const char *bar = strchr(p, '|');
    size_t len = bar ? (size_t)(bar - p) : strlen(p);
    const char *sep = used == 0 ? "" : bar ? ", " : " or ";
    used += (size_t)snprintf(out + used, cap - used, "%s.%.*s", sep, (int)len, p);
    p += len + (bar != NULL);
  }
}

static int has_extension(const char *path, const char *exts) {
  const char *dot = strrchr(path, '.');
  const char *slash = strrchr(path, '/');
  if (!dot || (slash && dot < slash))
    return 0;
  dot++;
  size_t n = strlen(dot);
  for (const char *p = exts; *p;) {
    const char *bar = strchr(p, '|');
    size_t len = bar ? (size_t)(bar - p) : strlen(p);
    if (len == n && strncasecmp(p, dot, n) == 0)
      return 1;
    p += len + (bar != NULL);
  }
  return 0;
}

void tool_check_output_path(const char *option, const char *path, const char *exts, int binary) {
  if (strcmp(path, "-") == 0) {
    static char what[4][64];
    static int claims;
    char *w = what[claims++ & 3];
    snprintf(w, sizeof what[0], "%s -", option);
    tool_claim_stdout(w);
    if (binary && isatty(STDOUT_FILENO)) {
      fprintf(stderr, "%s: %s -: standard output is a terminal: not writing binary data to it "
              "(redirect it, or name a file)\n", program, option);
      tool_exit(TOOL_EXIT_FAILURE);
      abort();
    }
    return;
  }
  struct stat st;
  size_t len = strlen(path);
  if (!*path || path[len - 1] == '/' || (stat(path, &st) == 0 && S_ISDIR(st.st_mode)))
    tool_usage_error("%s %s: is a folder; name the file to write", option, path);
  if (exts && !has_extension(path, exts)) {
    char list[96];
    list_extensions(exts, list, sizeof list);
    tool_usage_error("%s %s: the name must end in %s", option, path, list);
  }
  char dir[4096];
  const char *slash = strrchr(path, '/');
  if (!slash)
    snprintf(dir, sizeof dir, ".");
  else if (slash == path)
    snprintf(dir, sizeof dir, "/");
  else
    snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
  if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode)) {
    tool_error("%s %s: the folder %s does not exist", option, path, dir);
    tool_exit(TOOL_EXIT_FAILURE);
    abort();
  }
  if (access(dir, W_OK | X_OK) != 0) {
    tool_error("%s %s: the folder %s is not writable", option, path, dir);
    tool_exit(TOOL_EXIT_FAILURE);
    abort();
  }
}

/* An unlinked temporary file holding `size` bytes of `data` (or, when data
 * is NULL, all of standard input), reopened through /dev/fd. */
static const char *spool(const void *data, size_t size) {
  if (stdin_copy_count == 4) {
    tool_error("standard input: too many copies");
    return NULL;
  }
  const char *tmp = getenv("TMPDIR");
  char name[4096];
  snprintf(name, sizeof name, "%s/gf-stdin-XXXXXX", tmp && *tmp ? tmp : "/tmp");
  int fd = mkstemp(name);
  if (fd < 0) {
    tool_error("standard input: cannot make a temporary copy in %s: %s",
               tmp && *tmp ? tmp : "/tmp", strerror(errno));
    return NULL;
  }
  unlink(name); /* gone when the process ends, however it ends */
  int ok = 1;
  if (data) {
    const char *p = data;
    for (size_t left = size; ok && left;) {
      ssize_t w = write(fd, p, left);
      if (w < 0 && errno == EINTR)
        continue;
      ok = w > 0;
      if (ok)
        p += w, left -= (size_t)w;
    }
  } else {
    char buf[1 << 16];
    for (;;) {
      ssize_t r = read(STDIN_FILENO, buf, sizeof buf);
      if (r < 0 && errno == EINTR)
        continue;
      if (r <= 0) {
        ok = r == 0;
        break;
      }
      for (ssize_t off = 0; ok && off < r;) {
        ssize_t w = write(fd, buf + off, (size_t)(r - off));
        if (w < 0 && errno == EINTR)
          continue;
        ok = w > 0;
        off += w > 0 ? w : 0;
      }
    }
  }
  if (!ok) {
    tool_error("standard input: cannot copy it to a temporary file: %s", strerror(errno));
    close(fd);
    return NULL;
  }
  char *path = stdin_copies[stdin_copy_count++];
  snprintf(path, sizeof stdin_copies[0], "/dev/fd/%d", fd);
  return path;
}

const char *tool_stdin_file(void) {
  return spool(NULL, 0);
}

const char *tool_bytes_file(const void *data, size_t size) {
  return spool(data, size);
}

void tool_rename_stdin(gf_error *err) {
  for (int i = 0; i < stdin_copy_count; i++) {
    const char *p = stdin_copies[i];
    size_t n = strlen(p);
    char *at;
    while ((at = strstr(err->message, p)) != NULL) {
      char rest[sizeof err->message];
      snprintf(rest, sizeof rest, "%s", at + n);
      size_t head = (size_t)(at - err->message);
      snprintf(at, sizeof err->message - head, "standard input%s", rest);
    }
  }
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
    if (a->index >= a->argc) {
      /* The options are done: --json's report claims standard output. */
      if (a->json && !a->json_claimed) {
        a->json_claimed = 1;
        tool_claim_stdout("--json");
      }
      return 0;
    }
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

static char last_error[512];
unsigned long tool_json_documents;

void tool_error(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  va_list copy;
  va_copy(copy, ap);
  vsnprintf(last_error, sizeof last_error, fmt, copy);
  va_end(copy);
  vmessage(fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

const char *tool_last_error(void) {
  return last_error;
}

int tool_fail(const gf_error *err) {
  tool_error("%s", err->message[0] ? err->message : gf_status_string(err->status));
  return err->status == GF_ERR_ARGUMENT ? TOOL_EXIT_USAGE : TOOL_EXIT_FAILURE;
}

/* One line on stderr, when shown is set (-q hides notes, -v shows details). */
static void note_line(int shown, const char *fmt, va_list ap) {
  if (!shown)
    return;
  vmessage(fmt, ap);
  fputc('\n', stderr);
}

void tool_note(const tool_args *args, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  note_line(!args->quiet, fmt, ap);
  va_end(ap);
}

void tool_verbose(const tool_args *args, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  note_line(!args->quiet && args->verbose, fmt, ap);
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
  tool_json_documents++;
}

void json_format_version(tool_json *j, int major, int minor) {
  char v[32];
  snprintf(v, sizeof v, "%d.%d", major, minor);
  json_key(j, "format_version");
  json_string(j, v);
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
