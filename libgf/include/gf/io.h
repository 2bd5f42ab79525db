/* gf/io.h - atomic output files and bounded input.
 *
 * Every file libgf writes goes through gf_atomic_file: the data goes to an
 * unnamed temporary file in the destination's folder (O_TMPFILE where the file
 * system has it, else a hidden ".NAME.tmp.PID.XXXXXX", PID the writer's
 * process id), and gf_atomic_commit() puts it in place: with O_TMPFILE it
 * links the inode straight to the destination's name when that is absent,
 * else to a hidden ".NAME.tmp.PID.XXXXXX" renamed over the destination by the
 * next system call. The destination is always either the previous file or the
 * complete new one, so make never sees a half-written output.
 *
 * What an interrupted writer can leave beside the destination:
 *  - nothing, with O_TMPFILE, whatever the signal (kill -9 included), except
 *    a kill -9 (or crash) landing between the link and the rename of a
 *    commit over an existing destination: one ".NAME.tmp.PID.XXXXXX";
 *  - on the fallback, nothing after gf_atomic_abort, a failed commit, or a
 *    signal whose handler calls gf_atomic_abort_all_signal_safe (the gf
 *    commands catch SIGINT, SIGTERM, SIGHUP and SIGPIPE); a kill -9 or crash
 *    before the rename leaves its ".NAME.tmp.PID.XXXXXX".
 * Such a leftover is removed by the next gf_atomic_open() of the same
 * destination once no live process has its PID (a reused PID keeps it until
 * that process ends). Leftovers of earlier gf builds, named
 * ".NAME.tmp.XXXXXX", without a PID, are never removed automatically.
 *
 * Test hooks, environment variables that gf_atomic_open/commit read (see
 * libgf/src/common/atomic_file.c): GF_TEST_ATOMIC_KILL=STEP[:TERM|INT|HUP] raises
 * SIGKILL (or that signal) at STEP = open, write, sync, link or rename;
 * GF_TEST_ATOMIC_NO_TMPFILE=1 forces the named fallback. Not for production.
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

/* Opens a temporary file that will become `path` on commit, after removing
 * the stale ".NAME.tmp.PID.XXXXXX" beside path whose writer is gone (above).
 * path "-" means standard output: writes then go straight to stdout and
 * commit only flushes.
 * *fp receives the stream to write to; it stays owned by the gf_atomic_file. */
GF_API gf_status gf_atomic_open(const char *path, gf_atomic_file **out, FILE **fp,
                                gf_error *err);

/* Flushes, syncs and links or renames into place, then frees f. On failure
 * the destination is untouched and the temporary file is removed, except a
 * failure to close the file after it is in place (possible on a remote file
 * system only, the data having been synced): then the destination already
 * holds the new data and the error is still returned. */
GF_API gf_status gf_atomic_commit(gf_atomic_file *f, gf_error *err);

/* Discards the temporary file and frees f; accepts NULL. */
GF_API void gf_atomic_abort(gf_atomic_file *f);

/* Removes every named temporary file still open in this process (unnamed
 * O_TMPFILE ones vanish with the process anyway); async-signal-safe, for a
 * SIGINT/SIGTERM handler in a command. */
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
