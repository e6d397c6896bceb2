/*
 * ives-tire: the frequency-compatible tyre service (eqs. 12-18 and the magic
 * formula, tire_model.c). At each tyre period boundary t_n it reads the plant
 * state stamped t_n and the road window visible at t_n, and publishes the
 * linearised contact block predicted for [t_n + P, t_n + 2P], stamped t_n + P.
 */
#include "ives_service.h"
#include "tire_model.h"

/* The block from run `run`'s inputs visible at t_ns, stamped `stamp`. */
static int tire_publish(struct ives_service_ctx *c, const struct tire_model *m, uint32_t run,
                        int64_t t_ns, int64_t stamp, struct ives_tire_block *blk, struct ives_err *err)
{
    const struct ives_plant_msg *ps;
    const struct ives_road_window *w;
    int rc = ives_lab_get(c->lab, IVES_T_PLANT_STATE, run, t_ns, false, (const void **)&ps, err);
    if (rc == 0)
        rc = ives_lab_get(c->lab, IVES_T_ROAD_WINDOW, run,
                          ives_topic_visible_stamp(&c->s, IVES_T_ROAD_WINDOW, t_ns), false,
                          (const void **)&w, err);
    if (rc != 0)
        return rc;
    if (tire_compute_block(m, &ps->st, w, stamp, c->x.substep_s, c->x.tire_block_samples, blk, err) < 0)
        return ives_err_prefix(err, "tire at t = %.6f s: ", t_ns * 1e-9);
    return ives_lab_put(c->lab, IVES_T_TIRE_BLOCK, run, blk, err);
}

static int tire_run(struct ives_service_ctx *c, struct ives_err *err)
{
    static struct ives_tire_block blk;
    const int64_t p = ives_topic_period_ns(&c->s, IVES_T_TIRE_BLOCK);
    for (uint32_t run = 0; run < (uint32_t)c->n_runs; run++) {
        struct tire_model *m = NULL;
        double load = ives_static_load(&c->s, c->specs[run].structure);
        if (tire_model_create(&m, &c->s.tire, c->s.plant.k_t, c->s.wheel.r_t, load,
                              c->s.run.speed_mps / c->s.wheel.r_t, err) < 0)
            return -1;
        int rc = tire_publish(c, m, run, 0, 0, &blk, err);
        for (int64_t t = 0; rc == 0 && t < c->x.n_steps * c->x.h_ns; t += p)
            rc = tire_publish(c, m, run, t, t + p, &blk, err);
        tire_model_free(m);
        if (rc != 0)
            return rc;
    }
    return 0;
}

int main(int argc, char **argv)
{
    static const struct ives_service_ops ops = {.self = IVES_S_TIRE, .run = tire_run};
    return ives_service_main(argc, argv, &ops);
}
