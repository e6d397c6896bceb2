/*
 * ives_pace: wall-clock periods with absolute deadlines (ives_pace.h).
 */
#include "ives_pace.h"

#include <string.h>

#include "ives_clock.h"

void ives_pace_init(struct ives_pace *p, int64_t t0_ns, int64_t period_ns, int64_t phase_ns, int64_t n_slots)
{
    memset(p, 0, sizeof *p);
    p->t0_ns = t0_ns;
    p->period_ns = period_ns;
    p->phase_ns = phase_ns;
    p->n_slots = n_slots;
    p->k = -1;
    ives_hist_reset(&p->wake);
}

int64_t ives_pace_slot_start(const struct ives_pace *p, int64_t k)
{
    return p->t0_ns + p->phase_ns + k * p->period_ns;
}

int64_t ives_pace_next(struct ives_pace *p)
{
    if (p->next >= p->n_slots) {
        p->k = -1;
        return -1;
    }
    int64_t start = ives_pace_slot_start(p, p->next);
    ives_sleep_until_ns(start);
    ives_hist_add(&p->wake, ives_mono_ns() - start);
    p->k = p->next;
    p->slots++;
    return p->k;
}

void ives_pace_done(struct ives_pace *p, int64_t now_ns)
{
    if (p->k < 0)
        return;
    int64_t deadline = ives_pace_slot_start(p, p->k + 1);
    p->next = p->k + 1;
    if (now_ns > deadline) {
        int64_t over = now_ns - deadline;
        p->misses++;
        p->overrun_total_ns += over;
        if (over > p->overrun_max_ns)
            p->overrun_max_ns = over;
        /* the first slot that has not begun yet: the ones between are gone */
        int64_t ahead = (now_ns - ives_pace_slot_start(p, 0)) / p->period_ns + 1;
        /* slots past the run's end were never owed, so they are not skipped */
        if (ahead > p->n_slots)
            ahead = p->n_slots;
        p->skipped += (uint64_t)(ahead - p->next);
        p->next = ahead;
    }
}
