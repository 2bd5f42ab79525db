/* gf/parallel.h - the one thread pool of libgf, for its stages and for the
 * commands (after zstd's lib/common/pool.h, reduced to the fork/join gf
 * needs: no thread outlives a call).
 *
 * Determinism: the pool decides only where a body runs, never what it
 * computes. Callers split work so that results do not depend on the number
 * of workers or their timing: gf's outputs are byte-identical for any -j. */
#ifndef GF_PARALLEL_H
#define GF_PARALLEL_H

#include <stddef.h>

#include "gf/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The most workers one call uses. */
#define GF_PARALLEL_MAX_WORKERS 256

/* Workers for a request: `requested` when > 0, else the online cores; always
 * within 1..GF_PARALLEL_MAX_WORKERS. This is what `threads = 0` means in every
 * stage's options: all cores. */
GF_API unsigned gf_parallel_workers(int requested);

/* Runs body(ctx, w) once for every w in 0..workers-1 (w = 0 on the calling
 * thread, the others on threads of their own) and returns when all have
 * returned. A thread that cannot be started costs only parallelism: its body
 * then runs on the calling thread after body 0. Bodies that pull items from a
 * shared atomic counter therefore see every item exactly once. */
GF_API void gf_parallel_run(unsigned workers, void (*body)(void *ctx, unsigned worker),
                            void *ctx);

/* Runs fn(ctx, i, worker) for every i in 0..count-1 on at most `workers`
 * workers; items are handed out one at a time in increasing order. */
GF_API void gf_parallel_for(unsigned workers, size_t count,
                            void (*fn)(void *ctx, size_t i, unsigned worker), void *ctx);

#ifdef __cplusplus
}
#endif
#endif
