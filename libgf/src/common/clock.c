/* Clocks (common/clock.h). */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif
#include "common/clock.h"

#include <time.h>

static double clock_read(clockid_t id) {
  struct timespec ts;
  if (clock_gettime(id, &ts) != 0)
    return 0;
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double gf_clock_seconds(void) { return clock_read(CLOCK_MONOTONIC); }

double gf_clock_thread_cpu(void) { return clock_read(CLOCK_THREAD_CPUTIME_ID); }
