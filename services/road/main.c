/*
 * ives-road: the road service. At each road period boundary t_n it reads the
 * plant state stamped t_n (x, v) and publishes the road window of eq. 11
 * elevations ahead of the wheel, stamped t_n + P_road (docs/architecture.md).
 * The road model (road_model.c) is built once and shared by every run.
 */
#include <stdlib.h>

#include "ives_service.h"
#include "road_model.h"

struct road_service {
    struct road_model *road;
    struct ives_road_window window;
};

static int road_prepare(struct ives_service_ctx *c, struct ives_err *err)
{
    struct road_service *r = calloc(1, sizeof *r);
    if (!r)
        return ives_err_set(err, "out of memory");
    c->user = r;
    return road_model_create(&r->road, &c->s.road, c->s.run.speed_mps, c->x.road_x_min_m,
                             c->x.road_x_max_m, err);
}

/* The window from the plant state of run `run` at t_ns, stamped `stamp`. */
static int road_publish(struct ives_service_ctx *c, uint32_t run, int64_t t_ns, int64_t stamp,
                        struct ives_err *err)
{
    struct road_service *r = c->user;
    const struct ives_plant_msg *ps;
    int rc = ives_lab_get(c->lab, IVES_T_PLANT_STATE, run, t_ns, false, (const void **)&ps, err);
    if (rc != 0)
        return rc;
    if (road_fill_window(r->road, ps->st.x_m, ps->st.v_mps, c->x.road_lookahead_s, stamp,
                         &r->window, err) < 0)
        return ives_err_prefix(err, "road at t = %.6f s: ", t_ns * 1e-9);
    return ives_lab_put(c->lab, IVES_T_ROAD_WINDOW, run, &r->window, err);
}

static int road_run(struct ives_service_ctx *c, struct ives_err *err)
{
    const int64_t p = ives_topic_period_ns(&c->s, IVES_T_ROAD_WINDOW);
    for (uint32_t run = 0; run < (uint32_t)c->n_runs; run++) {
        /* the initial sample, stamped 0, then one per boundary */
        int rc = road_publish(c, run, 0, 0, err);
        for (int64_t t = 0; rc == 0 && t < c->x.n_steps * c->x.h_ns; t += p)
            rc = road_publish(c, run, t, t + p, err);
        if (rc != 0)
            return rc;
    }
    return 0;
}

static void road_cleanup(struct ives_service_ctx *c)
{
    struct road_service *r = c->user;
    if (r)
        road_model_free(r->road);
    free(r);
}

int main(int argc, char **argv)
{
    static const struct ives_service_ops ops = {
        .self = IVES_S_ROAD, .prepare = road_prepare, .run = road_run, .cleanup = road_cleanup};
    return ives_service_main(argc, argv, &ops);
}
