/* What the benchmark programs (bench/bench_*.c) share: clocks and the
 * median of repeated timings. */
#ifndef GF_BENCH_UTIL_H
#define GF_BENCH_UTIL_H

#include <stddef.h>

/* Seconds: wall clock (monotonic), this process's CPU time, this thread's. */
double bench_wall(void);
double bench_cpu(void);
double bench_thread_cpu(void);

/* A mesh's or image's name in the tables: the file name without its folder
 * and from its first dot on ("dir/closed-bunny.uv.obj" is "closed-bunny"),
 * written into buf. */
const char *bench_name(const char *path, char *buf, size_t size);

/* qsort's comparison of doubles, ascending. */
int bench_cmp_double(const void *a, const void *b);

/* Sorts v[0..n) and returns its median (the mean of the middle two for even
 * n); n > 0. */
double bench_median(double *v, int n);

#endif
