/* ives_clock: the monotonic wall clock and the lab's clock (see ives_clock.h). */
#include "ives_clock.h"

#include <errno.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <time.h>

/* The process's host shift and correction (ives_clock.h says why they are
 * the process's): read by every thread that stamps or sleeps, set by the
 * component that estimates the offset, between runs. */
static _Atomic int64_t clock_host_shift_ns;
static _Atomic int64_t clock_correction_ns;
static atomic_bool clock_reference;

double ives_clock_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int64_t clock_monotonic_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

int64_t ives_host_ns(void)
{
    return clock_monotonic_ns() + atomic_load_explicit(&clock_host_shift_ns, memory_order_relaxed);
}

int64_t ives_mono_ns(void)
{
    return ives_host_ns() + atomic_load_explicit(&clock_correction_ns, memory_order_relaxed);
}

int64_t ives_clock_to_monotonic_ns(int64_t t_ns)
{
    return t_ns - atomic_load_explicit(&clock_host_shift_ns, memory_order_relaxed)
           - atomic_load_explicit(&clock_correction_ns, memory_order_relaxed);
}

void ives_sleep_until_ns(int64_t t_ns)
{
    if (t_ns <= 0)
        return;
    int64_t m = ives_clock_to_monotonic_ns(t_ns);
    if (m <= 0)
        return;
    struct timespec ts = {.tv_sec = (time_t)(m / 1000000000), .tv_nsec = (long)(m % 1000000000)};
    /* an absolute deadline: a signal that interrupts the sleep does not move it */
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR)
        ;
}

void ives_clock_set_host_shift_ns(int64_t shift_ns)
{
    atomic_store(&clock_host_shift_ns, shift_ns);
}

void ives_clock_set_correction_ns(int64_t correction_ns)
{
    if (!atomic_load(&clock_reference))
        atomic_store(&clock_correction_ns, correction_ns);
}

void ives_clock_hold_reference(void)
{
    atomic_store(&clock_reference, true);
    atomic_store(&clock_correction_ns, 0);
}
