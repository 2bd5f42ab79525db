/* tools/common/tool.h - what every gf command shares: the option parser,
 * messages, progress on stderr, and a JSON writer. Not part of libgf; the
 * commands use only libgf's public headers besides this. */
#ifndef GF_TOOL_H
#define GF_TOOL_H

#include <stdint.h>
#include <stdio.h>

#include "gf/status.h"

/* Exit statuses, the same in every command and man page. */
enum { TOOL_EXIT_OK = 0, TOOL_EXIT_FAILURE = 1, TOOL_EXIT_USAGE = 2 };

/* ---- Options ---------------------------------------------------------- */

typedef struct tool_option {
  int id;           /* returned by tool_next_option; 0 ends the table */
  char short_name;  /* 0 for none */
  const char *name; /* long name without "--" */
  const char *arg;  /* metavariable for --help; NULL: takes no argument */
  const char *help; /* one line */
} tool_option;

/* Ids of the options every command has; a command's own ids start at 100. */
enum {
  OPT_HELP = 1,
  OPT_VERSION,
  OPT_QUIET,
  OPT_VERBOSE,
  OPT_OUTPUT,
  OPT_JSON,
  OPT_THREADS,
  OPT_PROGRESS,
  OPT_NO_PROGRESS
};

/* Table entries for the shared options, to place in a command's table. */
#define TOOL_OPT_HELP                                                                              \
  { OPT_HELP, 'h', "help", NULL, "print this help and exit" }
#define TOOL_OPT_VERSION                                                                           \
  { OPT_VERSION, 'V', "version", NULL, "print the version and exit" }
#define TOOL_OPT_QUIET                                                                             \
  { OPT_QUIET, 'q', "quiet", NULL, "print nothing but errors" }
#define TOOL_OPT_VERBOSE                                                                           \
  { OPT_VERBOSE, 'v', "verbose", NULL, "print more detail on stderr" }
#define TOOL_OPT_OUTPUT(what)                                                                      \
  { OPT_OUTPUT, 'o', "output", "FILE", what }
#define TOOL_OPT_JSON(what)                                                                        \
  { OPT_JSON, 0, "json", NULL, what }
#define TOOL_OPT_THREADS                                                                           \
  { OPT_THREADS, 'j', "threads", "N", "use N threads (default: all cores); output is the same" }
#define TOOL_OPT_PROGRESS                                                                          \
  {OPT_PROGRESS, 0, "progress", NULL, "show progress even when stderr is not a terminal"}, {       \
    OPT_NO_PROGRESS, 0, "no-progress", NULL, "never show progress"                                 \
  }

typedef struct tool_info {
  const char *name;     /* "gf-inspect" */
  const char *synopsis; /* "[OPTIONS] FILE..." */
  const char *summary;  /* one sentence */
  const char *details;  /* extra paragraphs for --help, or NULL */
  const tool_option *options;
} tool_info;

typedef struct tool_args {
  const tool_info *info;
  int argc;
  char **argv;
  int index;     /* next argv element */
  int short_pos; /* position inside a bundle of short options */
  int only_operands;
  char **operands; /* positional arguments, in order */
  int operand_count;
  /* State of the shared options, filled by tool_next_option. */
  int quiet, verbose, json, threads, progress; /* progress: -1 auto, 0 off, 1 on */
  int json_claimed; /* --json has claimed standard output (tool_claim_stdout) */
  const char *output;
} tool_args;

/* Installs signal handlers that remove temporary output files, and sets the
 * program name for messages. Call first. */
void tool_init(tool_args *args, const tool_info *info, int argc, char **argv);

/* Returns the id of the next option (its argument in *value), or 0 when the
 * options are done. Operands are collected in args->operands. The shared
 * options are handled here too (and returned, so a command may look at them):
 * --help prints help and exits 0, --version exits 0, a bad option or missing
 * argument prints a usage error and exits 2. */
int tool_next_option(tool_args *args, const char **value);

/* How the parser ends the process (--help, --version, bad usage): exit() by
 * default. A fuzz target replaces it with a function that longjmps out; it
 * must not return. */
extern void (*tool_exit)(int status);

/* Prints "gf-x: message" and exits 2 (bad usage). */
void tool_usage_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2), noreturn))
#endif
    ;

/* Parses a whole decimal integer in [lo, hi]; exits 2 naming the option on
 * failure. */
long tool_parse_long(const char *option, const char *value, long lo, long hi);
double tool_parse_double(const char *option, const char *value, double lo, double hi);

/* For a command that writes one output with -o: exits 2 when -o is missing
 * ("no output file (-o FORMS, or -o - for standard output)"), then checks it
 * as tool_check_output_path("-o", args->output, exts, binary) does.
 * tool_check_output() is the same for binary data of any name. */
void tool_check_output_ext(const tool_args *args, const char *forms, const char *exts, int binary);
void tool_check_output(const tool_args *args, const char *forms);

/* ---- Streams and outputs: one rule for every command ------------------ */

/* Standard output carries one stream. An output named "-" claims it, and so
 * do --json and --trace (tool_claim_stdout, or tool_check_output_path for
 * "-"); a second claim is bad usage (exit 2: "--json and -o - both want
 * standard output"). A text summary that would share it goes to standard
 * error instead: print it on tool_text_stream(). */
void tool_claim_stdout(const char *what);
/* stdout, or stderr when an output other than the summary claimed stdout. */
FILE *tool_text_stream(void);
/* What claimed standard output ("-o -", "--json"), or NULL. */
const char *tool_stdout_owner(void);

/* Checks an output named on the command line before any work is done, so
 * that a long computation never ends in a bad name:
 *  - "-" claims standard output (above); binary data (binary != 0) is never
 *    written to a terminal: "standard output is a terminal" and exit 1;
 *  - a file must not be a directory and its name must end in one of the
 *    extensions `exts` ("exr", "obj|ply|glb"; NULL: any name): exit 2;
 *  - its folder must exist and be writable: exit 1.
 * The messages name the option, the file and the folder. */
void tool_check_output_path(const char *option, const char *path, const char *exts, int binary);

/* An input named "-" may be read only once: exits 2 when two inputs (or an
 * input and --trace's rays) both want standard input. */
void tool_claim_stdin(const char *what);

/* A copy of standard input in an unlinked temporary file, for readers that
 * need a regular file (fields are read in bands): its path, "/dev/fd/N",
 * valid until the process ends, or NULL after printing why. */
const char *tool_stdin_file(void);
/* The same for bytes already read: a regular file holding them. */
const char *tool_bytes_file(const void *data, size_t size);
/* Replaces, in a libgf message, a path made by tool_stdin_file() or
 * tool_bytes_file() with "standard input". */
void tool_rename_stdin(gf_error *err);

/* ---- Messages --------------------------------------------------------- */

/* How messages name an input path: "standard input" for "-". */
const char *tool_input_name(const char *path);

/* "gf-x: message\n" on stderr. */
void tool_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

/* The text of the last tool_error() (or tool_fail()) message, "" if none:
 * for a --json report of a file that failed. */
const char *tool_last_error(void);

/* Prints a libgf error as "gf-x: message" and returns TOOL_EXIT_FAILURE, or
 * TOOL_EXIT_USAGE for GF_ERR_ARGUMENT. */
int tool_fail(const gf_error *err);

/* Prints "gf-x: message" on stderr unless quiet. */
void tool_note(const tool_args *args, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* -v: extra detail (timings, sizes, steps) as "gf-x: message" on stderr;
 * nothing without -v or with -q. -q prints errors only. */
void tool_verbose(const tool_args *args, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Seconds on a monotonic clock. */
double tool_seconds(void);

/* The -j value, or the number of online cores when it was not given. */
int tool_threads(const tool_args *args);

/* ---- Progress (stderr, only on a terminal unless --progress) ----------- */

typedef struct tool_progress {
  int enabled;
  const char *label;
  double last_shown;
  int last_percent;
} tool_progress;

void tool_progress_begin(tool_progress *p, const tool_args *args, const char *label);
/* fraction in [0,1]; cheap when disabled, and redraws at most 10 times a second. */
void tool_progress_update(tool_progress *p, double fraction);
void tool_progress_end(tool_progress *p);

/* A callback with the signature libgf's long-running calls take
 * (void *user, double fraction) that forwards to a tool_progress. */
void tool_progress_callback(void *user, double fraction);

/* ---- JSON output -------------------------------------------------------- */

typedef struct tool_json {
  FILE *fp;
  int depth;
  int first[64]; /* per depth: no element written yet */
  int after_key;
  int pretty;
} tool_json;

void json_begin(tool_json *j, FILE *fp, int pretty);
void json_end(tool_json *j); /* newline at the end of a document */
void json_object_begin(tool_json *j);
void json_object_end(tool_json *j);
void json_array_begin(tool_json *j);
void json_array_end(tool_json *j);
void json_key(tool_json *j, const char *key);
void json_string(tool_json *j, const char *s);
void json_int(tool_json *j, long long v);
void json_uint(tool_json *j, unsigned long long v);
void json_double(tool_json *j, double v); /* NaN/Inf become null */
void json_bool(tool_json *j, int v);
void json_null(tool_json *j);
void json_doubles(tool_json *j, const double *v, int n); /* an array */
/* "format_version": "MAJOR.MINOR", the one version key of every --json. */
void json_format_version(tool_json *j, int major, int minor);
/* How many JSON documents json_end() has finished. */
extern unsigned long tool_json_documents;

#endif
