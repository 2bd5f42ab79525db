/* The thread pool (gf/parallel.h). */
#include "gf/parallel.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <unistd.h>

unsigned gf_parallel_workers(int requested) {
  long n = requested;
  if (n <= 0)
    n = sysconf(_SC_NPROCESSORS_ONLN);
  if (n < 1)
    n = 1;
  if (n > GF_PARALLEL_MAX_WORKERS)
    n = GF_PARALLEL_MAX_WORKERS;
  return (unsigned)n;
}

typedef struct pool_slot {
  void (*body)(void *ctx, unsigned worker);
  void *ctx;
  unsigned worker;
} pool_slot;

static void *pool_thread(void *arg) {
  pool_slot *s = arg;
  s->body(s->ctx, s->worker);
  return NULL;
}

void gf_parallel_run(unsigned workers, void (*body)(void *ctx, unsigned worker), void *ctx) {
  if (workers > GF_PARALLEL_MAX_WORKERS)
    workers = GF_PARALLEL_MAX_WORKERS;
  if (workers <= 1) {
    body(ctx, 0);
    return;
  }
  pthread_t th[GF_PARALLEL_MAX_WORKERS];
  pool_slot slot[GF_PARALLEL_MAX_WORKERS];
  unsigned char started[GF_PARALLEL_MAX_WORKERS] = {0};
  for (unsigned w = 1; w < workers; w++) {
    slot[w] = (pool_slot){body, ctx, w};
    started[w] = pthread_create(&th[w], NULL, pool_thread, &slot[w]) == 0;
  }
  body(ctx, 0);
  for (unsigned w = 1; w < workers; w++)
    if (!started[w])
      body(ctx, w);
  for (unsigned w = 1; w < workers; w++)
    if (started[w])
      pthread_join(th[w], NULL);
}

typedef struct pool_for_job {
  void (*fn)(void *ctx, size_t i, unsigned worker);
  void *ctx;
  size_t count;
  atomic_size_t next;
} pool_for_job;

static void pool_for_body(void *arg, unsigned worker) {
  pool_for_job *j = arg;
  for (;;) {
    size_t i = atomic_fetch_add(&j->next, 1);
    if (i >= j->count)
      return;
    j->fn(j->ctx, i, worker);
  }
}

void gf_parallel_for(unsigned workers, size_t count, void (*fn)(void *ctx, size_t i, unsigned worker),
                 void *ctx) {
  pool_for_job j = {fn, ctx, count, 0};
  if (workers > count)
    workers = count ? (unsigned)(count < GF_PARALLEL_MAX_WORKERS ? count : GF_PARALLEL_MAX_WORKERS) : 1;
  gf_parallel_run(workers, pool_for_body, &j);
}
