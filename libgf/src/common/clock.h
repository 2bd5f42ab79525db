/* Clocks for the reports' timings (never for results). */
#ifndef GF_COMMON_CLOCK_H
#define GF_COMMON_CLOCK_H

/* Seconds on the monotonic clock, from an arbitrary origin. */
double gf_clock_seconds(void);
/* CPU seconds used by the calling thread; 0 where the clock is missing. */
double gf_clock_thread_cpu(void);

#endif
