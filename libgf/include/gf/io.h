/* gf/io.h - atomic output files and bounded input.
 *
 * Every file libgf writes goes through gf_atomic_file: the data goes to an
 * unnamed temporary file in the destination's folder (O_TMPFILE where the file
 * system has it, else a hidden ".NAME.tmp.XXXXXX" that is removed on failure),
 * and gf_atomic_commit() renames it over the destination. An interrupted
 * writer (even kill -9, where O_TMPFILE works) leaves the previous file intact
 * and no temporary file behind, so make never sees a half-written output.
 */
#ifndef GF_IO_H
#define GF_IO_H

#include <stdio.h>
#include <stdint.h>
#include "gf/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct gf_atomic_file gf_atomic_file;

/* Opens a temporary file that will become `path` on commit. path "-" means
 * standard output: writes then go straight to stdout and commit only flushes.
 * *fp receives the stream to write to; it stays owned by the gf_atomic_file. */
GF_API gf_status gf_atomic_open(const char *path, gf_atomic_file **out, FILE **fp,
                                gf_error *err);

/* Flushes, syncs and renames into place, then frees f. On failure the
 * destination is untouched and the temporary file is removed. */
GF_API gf_status gf_atomic_commit(gf_atomic_file *f, gf_error *err);

/* Discards the temporary file and frees f; accepts NULL. */
GF_API void gf_atomic_abort(gf_atomic_file *f);

/* Removes every temporary file still open in this process; async-signal-safe,
 * for a SIGINT/SIGTERM handler in a command. */
GF_API void gf_atomic_abort_all_signal_safe(void);

/* Reads a whole file ("-" for standard input) into a malloc'd buffer, refusing
 * more than max_bytes (0 means the default of 4 GiB). The buffer gets one
 * extra zero byte after *size, so text parsers may treat it as a C string.
 * Free it with gf_free(). */
GF_API gf_status gf_read_file(const char *path, size_t max_bytes, void **data, size_t *size,
                              gf_error *err);

/* Frees memory that libgf allocated for the caller (buffers from
 * gf_read_file and similar); accepts NULL. */
GF_API void gf_free(void *p);

#ifdef __cplusplus
}
#endif
#endif
