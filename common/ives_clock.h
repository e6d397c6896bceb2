/* ives_clock: the wall clock for the timing of runs and benchmarks (s), and
 * the lab's clock for real time (integer ns).
 *
 * The lab's clock is the plant host's CLOCK_MONOTONIC (docs/deploying.md,
 * "Clocks"). A process on another host reads its own host's clock and adds
 * the correction it estimated from the plant (common/lab/ives_rt_clock.c):
 *   host clock = CLOCK_MONOTONIC + host shift (0, or a test's offset)
 *   lab clock  = host clock + correction
 * Both are the process's, not a handle's: they are its host's, like
 * CLOCK_MONOTONIC itself, and every component in the process shares them. */
#ifndef IVES_CLOCK_H
#define IVES_CLOCK_H

#include <stdint.h>

/* CLOCK_MONOTONIC in seconds: durations measured inside one process. */
double ives_clock_s(void);

/* The lab's clock in ns. */
int64_t ives_mono_ns(void);

/* This host's clock in ns (the lab's clock before the correction). */
int64_t ives_host_ns(void);

/* Sleeps until the lab's clock reaches t_ns (absolute; at once if it has). */
void ives_sleep_until_ns(int64_t t_ns);

/* The lab's clock time t_ns as CLOCK_MONOTONIC, for an absolute wait on a
 * CLOCK_MONOTONIC condition variable. */
int64_t ives_clock_to_monotonic_ns(int64_t t_ns);

/* Shifts this host's clock by shift_ns: a test's artificial offset. */
void ives_clock_set_host_shift_ns(int64_t shift_ns);

/* Sets the correction, lab clock minus host clock, ns; nothing once this
 * process's clock is the reference. */
void ives_clock_set_correction_ns(int64_t correction_ns);
/* This process's host clock is the lab's (it holds the plant): no correction. */
void ives_clock_hold_reference(void);
int64_t ives_clock_correction_ns(void);

#endif
