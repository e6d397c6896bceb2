/*
 * road_service: the road component. At each road period boundary t_n it reads the
 * plant state (x, v) and publishes the road window of eq. 11 elevations
 * ahead of the wheel, stamped t_n + P_road (docs/architecture.md). The road
 * model (road_model.c) is built once and shared by every run; a deployment
 * that holds one already (ives-sim's runs share theirs) hands it over
 * (ives_component_given), and it is then borrowed, not freed.
 */
#include "road_service.h"

#include "ives_service.h"
#include "road_model.h"

struct road_service {
    const struct road_model *road;
    struct road_model *own;      /* the road built here, NULL when borrowed */
    struct ives_road_window window;
};

static ives_return_t road_init(struct ives_service_ctx *c, struct ives_err *err)
{
    struct road_service *r = c->user;
    if (c->given) {
        r->road = c->given->road;
        return r->road ? IVES_RC_OK : ives_err_set(err, "road: the deployment gave no road model");
    }
    if (road_model_create(&r->own, &c->s.road, c->s.run.speed_mps, c->x.road_x_min_m, c->x.road_x_max_m,
                          err) < 0)
        return IVES_RC_ERROR;
    r->road = r->own;
    return IVES_RC_OK;
}

/* The window from the plant state of run `run` at t_ns, stamped `stamp`. */
static int road_publish(struct ives_service_ctx *c, uint32_t run, int64_t t_ns, int64_t stamp,
                        struct ives_err *err)
{
    struct road_service *r = c->user;
    const struct ives_plant_msg *ps;
    int rc = ives_service_input(c, IVES_T_PLANT_STATE, run, t_ns, (const void **)&ps, NULL, err);
    if (rc == IVES_RC_NONE)
        return 0;
    if (rc != 0)
        return rc;
    if (road_fill_window(r->road, ps->st.x_m, ps->st.v_mps, c->x.road_lookahead_s, stamp, &r->window, err) < 0)
        return ives_err_prefix(err, "road at t = %.6f s: ", t_ns * 1e-9);
    return ives_service_output(c, IVES_T_ROAD_WINDOW, run, &r->window, NULL, err);
}

static ives_return_t road_prologue(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    return road_publish(c, run, 0, 0, err);
}

static ives_return_t road_boundary(struct ives_service_ctx *c, uint32_t run, int64_t t_ns, struct ives_err *err)
{
    return road_publish(c, run, t_ns, t_ns + c->period_ns, err);
}

static void road_finish(struct ives_service_ctx *c)
{
    struct road_service *r = c->user;
    road_model_free(r->own);
    r->own = NULL;
    r->road = NULL;
}

const struct ives_component ives_road_component = {
    .self = IVES_S_ROAD,
    .state_size = sizeof(struct road_service),
    .init = road_init,
    .prologue = road_prologue,
    .step = road_boundary,
    .finish = road_finish,
};
