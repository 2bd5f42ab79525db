/* tools/common/report.h - the --json report of a command that turns one
 * input into one output (gf-param, gf-gimage, gf-field): one pretty JSON
 * object on stdout that starts with "input" and "output". Its members are
 * written from a table of fields, so that a report reads as the list of
 * what it holds, in the order it is written. */
#ifndef GF_TOOL_REPORT_H
#define GF_TOOL_REPORT_H

#include <stddef.h>

#include "tool.h"

typedef enum report_type {
  REPORT_UINT,
  REPORT_INT,
  REPORT_DOUBLE, /* NaN and infinities become null */
  REPORT_BOOL,
  REPORT_STRING,
  REPORT_OBJECT, /* opens a nested object; REPORT_OBJECT_END closes it */
  REPORT_OBJECT_END
} report_type;

typedef struct report_field {
  const char *key; /* NULL for REPORT_OBJECT_END */
  report_type type;
  union {
    unsigned long long u;
    long long i;
    double d;
    const char *s;
  } v;
} report_field;

/* The table entries: a key and a value of each type. */
// clang-format off
#define REPORT_U(key, x) {(key), REPORT_UINT, {.u = (x)}}
#define REPORT_I(key, x) {(key), REPORT_INT, {.i = (x)}}
#define REPORT_D(key, x) {(key), REPORT_DOUBLE, {.d = (x)}}
#define REPORT_B(key, x) {(key), REPORT_BOOL, {.i = (x) != 0}}
#define REPORT_S(key, x) {(key), REPORT_STRING, {.s = (x)}}
#define REPORT_OBJ(key) {(key), REPORT_OBJECT, {.u = 0}}
#define REPORT_OBJ_END {NULL, REPORT_OBJECT_END, {.u = 0}}
// clang-format on
#define REPORT_COUNT(table) (sizeof(table) / sizeof((table)[0]))

/* Starts the document on stdout: '{', "input": input, "output": output. */
void report_begin(tool_json *j, const char *input, const char *output);

/* Writes each field of the table as a member of the current object. */
void report_fields(tool_json *j, const report_field *fields, size_t count);

/* Closes the object and ends the document. */
void report_end(tool_json *j);

#endif
