/*
 * ives_exchange_rule: the exchange rule of docs/architecture.md, in the one
 * place every transport reads it (in-process, DDS lockstep; the DDS real-time
 * transport hands over the newest sample instead, and the recorder uses the
 * same grid to know when a run is complete).
 *   A component with period P publishes, at each of its boundaries t_n, its
 *   next sample stamped t_n + P (the plant: its state at t_n, stamped t_n);
 *   at t it sees of topic T the sample stamped with the latest stamp <= t on
 *   the grid of T's publisher. Nothing read at t was computed from data
 *   stamped t (but the plant's state), so there is no algebraic loop.
 * Times are integer ns of simulation time.
 */
#ifndef IVES_EXCHANGE_RULE_H
#define IVES_EXCHANGE_RULE_H

#include <stdbool.h>
#include <stdint.h>

#include "ives_exchange.h"
#include "ives_lab.h"
#include "ives_scenario.h"

struct ives_service_ctx;

/* Period of topic t's publisher, ns. */
int64_t ives_topic_period_ns(const struct ives_scenario *s, enum ives_topic t);

/* The stamp of topic t's sample that is visible at boundary t_ns: the latest
 * stamp <= t_ns on its publisher's grid. */
int64_t ives_topic_visible_stamp(const struct ives_scenario *s, enum ives_topic t, int64_t t_ns);

/* The last stamp topic t has in a run of x->n_steps base steps: its samples
 * are stamped 0, P, 2P, ... up to it, that many plus one in all. */
int64_t ives_topic_run_last_stamp(const struct ives_scenario *s, const struct ives_exchange *x, enum ives_topic t);
int64_t ives_topic_last_stamp(const struct ives_service_ctx *c, enum ives_topic t);

/* Whether topic t is published in a run (the control only in ass_dvas runs). */
bool ives_topic_in_spec(const struct ives_run_spec *spec, enum ives_topic t);
bool ives_topic_in_run(const struct ives_service_ctx *c, enum ives_topic t, int r);

#endif
