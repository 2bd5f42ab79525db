/* gf-inspect's per-kind summaries. main.c identifies each file by its
 * content and calls the function for its kind; each kind lives in its own
 * inspect_KIND.c. */
#ifndef GF_INSPECT_H
#define GF_INSPECT_H

#include <stddef.h>

#include "tool.h"

typedef struct inspect_options {
  const tool_args *args;
  int json;            /* print one JSON object (the caller opened nothing) */
  const char *png;     /* --png OUT: write a picture, or NULL */
  const char *channel; /* --channel NAME for --png, or NULL */
  const char *rows;    /* --rows A:B for field pictures, or NULL */
  int trace;           /* --trace: read rays on stdin (.gfp) */
  const char *lookup;  /* --lookup MODE for --trace, or NULL */
  int mesh_format;     /* --format: a gf_mesh_format, 0 to sniff */
  const char *mesh;    /* --mesh NAME|INDEX (glTF), or NULL */
} inspect_options;

/* Each returns TOOL_EXIT_OK, or prints "gf-inspect: FILE: problem" on stderr
 * and returns TOOL_EXIT_FAILURE. `data`, `size` hold
 * * the whole file (all of standard input when path is "-"). */
int inspect_mesh(const char *path, const void *data, size_t size, const inspect_options *o);

/* OpenEXR files: geometry images and geometry fields (inspect_exr.c tells
 * them apart by their channels and attributes). `data` NULL: read the file;
 * else `data` holds the whole file ("-": standard input). */
int inspect_exr(const char *path, const void *data, size_t size, const inspect_options *o);

/* Called by inspect_exr() once it has told the kind apart: a geometry image
 * from the bytes already read (inspect_gimage.c), a field from its path
 * (inspect_field.c reads it in bands; `shown` names it in messages and the
 * report, "-" for a copy of standard input). */
int inspect_gimage_exr(const char *path, const void *data, size_t size, const inspect_options *o);
int inspect_field_exr(const char *path, const char *shown, const inspect_options *o);

/* Exits 2 when an option given does nothing for a file of this kind
 * ("mesh", "geometry image", "geometry field", ".gfp file"). */
void inspect_check_kind(const char *name, const char *kind, const inspect_options *o);

/* Where a summary in text goes: stdout, or stderr when --png - has it. */
#define INSPECT_OUT tool_text_stream()

/* .gfp runtime assets. `data` NULL: read the file. */
int inspect_gfp(const char *path, const void *data, size_t size, const inspect_options *o);

#endif
