/* ives_clock: wall-clock time for the timing of runs and benchmarks, s. */
#ifndef IVES_CLOCK_H
#define IVES_CLOCK_H

/* CLOCK_MONOTONIC in seconds. */
double ives_clock_s(void);

#endif
