/* ives_clock: monotonic wall clock in seconds (see ives_clock.h). */
#include "ives_clock.h"

#include <time.h>

double ives_clock_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
