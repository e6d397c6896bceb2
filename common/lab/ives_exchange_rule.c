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

int64_t ives_topic_last_stamp(const struct ives_service_ctx *c, enum ives_topic t)
{
    if (t == IVES_T_PLANT_STATE)
        return c->x.n_steps * c->x.h_ns;
    /* boundaries k < n_steps on the publisher's grid, each stamped k h + P */
    int64_t p = ives_topic_period_ns(&c->s, t);
    int64_t last_boundary = (c->x.n_steps - 1) * c->x.h_ns / p * p;
    return last_boundary + p;
}

bool ives_topic_in_run(const struct ives_service_ctx *c, enum ives_topic t, int r)
{
    return t != IVES_T_CONTROL || c->specs[r].structure == PLANT_ASS_DVAS;
}
