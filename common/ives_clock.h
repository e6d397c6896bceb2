/* ives_clock: the wall clock for the timing of runs and benchmarks (s), and
 * for the lab's real-time mode (CLOCK_MONOTONIC in integer ns, the one
 * clock that every process on a host shares). */
#ifndef IVES_CLOCK_H
#define IVES_CLOCK_H

#include <stdint.h>

/* CLOCK_MONOTONIC in seconds. */
double ives_clock_s(void);

/* CLOCK_MONOTONIC in ns. */
int64_t ives_mono_ns(void);

/* Sleeps until CLOCK_MONOTONIC reaches t_ns (absolute; at once if it has). */
void ives_sleep_until_ns(int64_t t_ns);

#endif
