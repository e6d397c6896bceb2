/*
 * ives_pace: a process's wall-clock period in real-time mode. Slot k starts
 * at t0 + phase + k P on CLOCK_MONOTONIC (the common start t0 agreed over
 * DDS), and the process sleeps to it with an absolute deadline (no busy
 * waiting). A slot whose work ends after the next slot's start is a deadline
 * miss: it is counted with its overrun, and the process goes on at the next
 * slot still ahead, skipping the ones already past instead of catching up.
 * Pure: no DDS, so that it can be tested on its own. Units: ns.
 */
#ifndef IVES_PACE_H
#define IVES_PACE_H

#include <stdbool.h>
#include <stdint.h>

#include "ives_hist.h"

struct ives_pace {
    int64_t t0_ns;            /* the common start, CLOCK_MONOTONIC */
    int64_t period_ns;
    int64_t phase_ns;         /* this process's offset into each period */
    int64_t n_slots;
    int64_t k;                /* the slot being worked, -1 before the first */
    int64_t next;             /* the next slot to run */
    uint64_t slots;           /* slots run */
    uint64_t misses;          /* deadline misses */
    uint64_t skipped;         /* slots skipped after a miss */
    int64_t overrun_max_ns, overrun_total_ns;
    struct ives_hist wake;    /* wake-up time minus the slot's start */
};

void ives_pace_init(struct ives_pace *p, int64_t t0_ns, int64_t period_ns, int64_t phase_ns, int64_t n_slots);
/* The start of slot k. */
int64_t ives_pace_slot_start(const struct ives_pace *p, int64_t k);
/* Sleeps to the next slot and returns its index; -1 after the last. */
int64_t ives_pace_next(struct ives_pace *p);
/* The slot's work is done at now_ns (CLOCK_MONOTONIC): counts a miss when
 * the next slot has begun, and moves on past the slots already gone. */
void ives_pace_done(struct ives_pace *p, int64_t now_ns);

#endif
