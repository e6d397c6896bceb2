/*
 * tire_service: the frequency-compatible tyre component (eqs. 12-18 and the magic
 * formula, tire_model.c). At each tyre period boundary t_n it reads the
 * plant state and the road window visible at t_n, and publishes the
 * linearised contact block predicted for [t_n + P, t_n + 2P], stamped
 * t_n + P. In real time a road window too old to cover the block's reach is
 * a stale input: the block is not published, and the plant holds the last.
 */
#include "tire_service.h"

#include <stdio.h>

#include "ives_service.h"
#include "tire_model.h"

struct tire_service {
    struct tire_model *m;
    struct ives_tire_block blk;
    bool uncovered;            /* in an episode of road windows that do not reach */
};

static ives_return_t tire_run_begin(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct tire_service *v = c->user;
    double load = ives_static_load(&c->s, c->specs[run].structure);
    return tire_model_create(&v->m, &c->s.tire, c->s.plant.k_t, c->s.wheel.r_t, load,
                             c->s.run.speed_mps / c->s.wheel.r_t, err);
}

/* Whether window w holds the road the block predicted from ps reads: the
 * wheel's path over the block, plus the contact patch and one grid step
 * for the slope either side (tire_compute_block). */
static bool tire_window_reaches(const struct ives_service_ctx *c, const struct ives_plant_state *ps,
                                const struct ives_road_window *w, int64_t stamp)
{
    double lead_s = (double)(stamp - ps->t_ns) * 1e-9;
    double span_s = lead_s + (c->x.tire_block_samples - 1) * c->x.substep_s;
    double reach = c->s.tire.sigma_c_m + 2.0 * w->dx_m;
    double x_lo = ps->x_m + ps->v_mps * lead_s - reach, x_hi = ps->x_m + ps->v_mps * span_s + reach;
    return w->count >= 2 && x_lo >= w->x0_m && x_hi <= w->x0_m + (w->count - 1) * w->dx_m;
}

/* The block from run `run`'s inputs visible at t_ns, stamped `stamp`. */
static int tire_publish(struct ives_service_ctx *c, uint32_t run, int64_t t_ns, int64_t stamp,
                        struct ives_err *err)
{
    struct tire_service *v = c->user;
    const struct ives_plant_msg *ps;
    const struct ives_road_window *w;
    int rc = ives_service_input(c, IVES_T_PLANT_STATE, run, t_ns, (const void **)&ps, NULL, err);
    if (rc == 0)
        rc = ives_service_input(c, IVES_T_ROAD_WINDOW, run, t_ns, (const void **)&w, NULL, err);
    if (rc != 0)
        return rc == IVES_RC_NONE ? 0 : rc;
    if (c->realtime && !tire_window_reaches(c, &ps->st, w, stamp)) {
        if (!v->uncovered)
            fprintf(c->log, "ives-tire: at t = %.6f s the road window stamped %.6f s does not reach the "
                    "block's road; holding the last block\n", t_ns * 1e-9, w->t_ns * 1e-9);
        v->uncovered = true;
        return 0;
    }
    v->uncovered = false;
    if (tire_compute_block(v->m, &ps->st, w, stamp, c->x.substep_s, c->x.tire_block_samples, &v->blk, err) < 0)
        return ives_err_prefix(err, "tire at t = %.6f s: ", t_ns * 1e-9);
    return ives_service_output(c, IVES_T_TIRE_BLOCK, run, &v->blk, NULL, err);
}

static ives_return_t tire_prologue(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    return tire_publish(c, run, 0, 0, err);
}

static ives_return_t tire_boundary(struct ives_service_ctx *c, uint32_t run, int64_t t_ns, struct ives_err *err)
{
    return tire_publish(c, run, t_ns, t_ns + c->period_ns, err);
}

static void tire_run_end(struct ives_service_ctx *c, uint32_t run)
{
    struct tire_service *v = c->user;
    (void)c;
    (void)run;
    tire_model_free(v->m);
    v->m = NULL;
}

const struct ives_component ives_tire_component = {
    .state_size = sizeof(struct tire_service),
    .self = IVES_S_TIRE,
    .run_begin = tire_run_begin,
    .prologue = tire_prologue,
    .step = tire_boundary,
    .run_end = tire_run_end,
};
