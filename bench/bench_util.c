/* Clocks and medians for the benchmark programs (bench_util.h). */
#include "bench_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double seconds(clockid_t clock) {
  struct timespec t;
  clock_gettime(clock, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

double bench_wall(void) {
  return seconds(CLOCK_MONOTONIC);
}

double bench_cpu(void) {
  return seconds(CLOCK_PROCESS_CPUTIME_ID);
}

double bench_thread_cpu(void) {
  return seconds(CLOCK_THREAD_CPUTIME_ID);
}

const char *bench_name(const char *path, char *buf, size_t size) {
  const char *base = strrchr(path, '/');
  snprintf(buf, size, "%s", base ? base + 1 : path);
  char *dot = strchr(buf, '.');
  if (dot && dot != buf)
    *dot = 0;
  return buf;
}

int bench_cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

double bench_median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, bench_cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
