/*
 * ives_latency: the latency the scenario injects on a link of the lab, on
 * the receiving side ([latency] keys, run.mode = realtime): a fixed delay,
 * a step in it at a given simulation time, a jitter (none, uniform:W, normal:SD or exp:MEAN, all in ms) and a loss
 * percentage. A run draws every sample's delay and fate from its own
 * generator, seeded from the scenario (ives_latency_seed), so the injected
 * part of a run is reproducible; the network's own part is not. Units: ms in
 * the keys, ns in the draws.
 */
#ifndef IVES_LATENCY_H
#define IVES_LATENCY_H

#include <stdint.h>

#include "ives_err.h"
#include "ives_rng.h"
#include "ives_scenario.h"

/* Parses a jitter key: "none", "uniform:W", "normal:SD" or "exp:MEAN", with
 * a finite number of ms in (0, 1000]. */
int ives_latency_parse_jitter(const char *text, int *kind, double *ms, struct ives_err *err);

/* Whether the link injects anything at all. */
int ives_latency_active(const struct ives_link_latency *l, double extra_delay_ms);

/* The delay the link injects on a sample stamped t_ns before any jitter,
 * ms: its fixed delay, extra_delay_ms, and its step once t_ns reaches it. */
double ives_latency_base_ms(const struct ives_link_latency *l, double extra_delay_ms, int64_t t_ns);

/* The injected delay of a sample stamped t_ns, ns (>= 0): the fixed delay
 * plus extra_delay_ms (a run's tau on the control link), plus the step from
 * its time on, plus a jitter draw, clipped at 0; or -1 when the sample is to
 * be dropped. */
int64_t ives_latency_draw(const struct ives_link_latency *l, double extra_delay_ms, int64_t t_ns,
                          struct ives_rng *rng);

/* The seed of the generator of (link, receiving process, run): from road.seed. */
uint64_t ives_latency_seed(const struct ives_scenario *s, int link, int receiver, uint32_t run_index);

#endif
