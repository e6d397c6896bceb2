/*
 * ives_exchange: the exchange constants of a scenario (ives_exchange.h).
 */
#include "ives_exchange.h"

#include <math.h>

void ives_exchange_init(struct ives_exchange *x, const struct ives_scenario *s)
{
    const struct ives_run_params *r = &s->run;
    x->h_ns = ives_exchange_ns(s);
    x->n_steps = (int64_t)llround(r->duration_s * 1e9) / x->h_ns;
    x->substep_s = r->substep_us * 1e-6;
    x->srm_block_samples = ives_block_samples(s->srm_period_steps, r->exchange_us, r->substep_us);
    x->tire_block_samples = ives_block_samples(s->tire_period_steps, r->exchange_us, r->substep_us);
    /* The tyre at t_k predicts up to t_k + 2 P_tire from a window computed at
     * most 2 P_road - h earlier (docs/architecture.md). */
    double h = r->exchange_us * 1e-6;
    x->road_lookahead_s = 2.0 * h * (double)(s->road_period_steps + s->tire_period_steps);
    double v = r->speed_mps;
    x->road_x_min_m = -(s->road.window_back_m + 1.0);
    x->road_x_max_m = 1.25 * v * r->duration_s + 1.5 * v * x->road_lookahead_s +
                      s->road.window_ahead_m + 1.0;
}
