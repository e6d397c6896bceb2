/*
 * ives_exchange_rule: which sample of a topic is visible at a step, and the
 * last stamp of a run (ives_exchange_rule.h). Integer ns.
 */
#include "ives_exchange_rule.h"

#include "ives_service.h"

int64_t ives_topic_period_ns(const struct ives_scenario *s, enum ives_topic t)
{
    return ives_service_period_steps(s, ives_topic_publisher(t)) * ives_exchange_ns(s);
}

int64_t ives_topic_visible_stamp(const struct ives_scenario *s, enum ives_topic t, int64_t t_ns)
{
    int64_t p = ives_topic_period_ns(s, t);
    return t_ns / p * p;
}

int64_t ives_topic_run_last_stamp(const struct ives_scenario *s, const struct ives_exchange *x, enum ives_topic t)
{
    if (t == IVES_T_PLANT_STATE)
        return x->n_steps * x->h_ns;
    /* boundaries k < n_steps on the publisher's grid, each stamped k h + P */
    int64_t p = ives_topic_period_ns(s, t);
    int64_t last_boundary = (x->n_steps - 1) * x->h_ns / p * p;
    return last_boundary + p;
}

int64_t ives_topic_last_stamp(const struct ives_service_ctx *c, enum ives_topic t)
{
    return ives_topic_run_last_stamp(&c->s, &c->x, t);
}

bool ives_topic_in_spec(const struct ives_run_spec *spec, enum ives_topic t)
{
    return t != IVES_T_CONTROL || spec->structure == PLANT_ASS_DVAS;
}

bool ives_topic_in_run(const struct ives_service_ctx *c, enum ives_topic t, int r)
{
    return ives_topic_in_spec(&c->specs[r], t);
}
