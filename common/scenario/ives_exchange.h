/*
 * ives_exchange: the constants of a scenario's multi-rate exchange
 * (docs/architecture.md), computed once per scenario and shared by the
 * reference runner and the lab services: the base step, the run length in
 * steps, the block sizes, the road window's look-ahead and the road range.
 * Units: ns for times on the exchange grid, s and m otherwise.
 */
#ifndef IVES_EXCHANGE_H
#define IVES_EXCHANGE_H

#include <stdint.h>

#include "ives_scenario.h"

struct ives_exchange {
    int64_t h_ns;               /* base exchange step = the plant's period, ns */
    int64_t n_steps;            /* base steps per run */
    double substep_s;           /* block sample spacing and record interval, s */
    int srm_block_samples;      /* samples per SRM block, both ends included */
    int tire_block_samples;     /* samples per tyre block */
    double road_lookahead_s;    /* how far ahead of the wheel a road window reaches, s */
    double road_x_min_m;        /* the road range a run can reach, m */
    double road_x_max_m;
};

void ives_exchange_init(struct ives_exchange *x, const struct ives_scenario *s);

#endif
