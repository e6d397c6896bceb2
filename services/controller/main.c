/*
 * ives-controller: the H-infinity state feedback u = sat(K x(t - tau))
 * (controller_model.c) of the ass_dvas runs. At each controller period
 * boundary t_n it reads the plant state stamped t_n and publishes u stamped
 * t_n + P. The delay tau is counted in controller periods of simulation time,
 * as in ives-sim; runs without an active suspension publish nothing.
 */
#include "controller_model.h"
#include "ives_gains.h"
#include "ives_service.h"

static struct controller_gains controller_gains_of_case[IVES_NCASES];

static int controller_prepare(struct ives_service_ctx *c, struct ives_err *err)
{
    return ives_gains_load_cases(&c->s, controller_gains_of_case, err);
}

static int controller_run_one(struct ives_service_ctx *c, uint32_t run, struct controller_model *m,
                              struct ives_err *err)
{
    const int64_t p = ives_topic_period_ns(&c->s, IVES_T_CONTROL);
    struct ives_control u = {.t_ns = 0, .u_n = 0.0, .u_raw_n = 0.0};
    int rc = ives_lab_put(c->lab, IVES_T_CONTROL, run, &u, err);
    for (int64_t t = 0; rc == 0 && t < c->x.n_steps * c->x.h_ns; t += p) {
        const struct ives_plant_msg *ps;
        rc = ives_lab_get(c->lab, IVES_T_PLANT_STATE, run, t, false, (const void **)&ps, err);
        if (rc != 0)
            break;
        if (controller_step(m, &ps->st, t + p, &u, err) < 0)
            return ives_err_prefix(err, "controller at t = %.6f s: ", t * 1e-9);
        rc = ives_lab_put(c->lab, IVES_T_CONTROL, run, &u, err);
    }
    return rc;
}

static int controller_run(struct ives_service_ctx *c, struct ives_err *err)
{
    const double period_s = ives_topic_period_ns(&c->s, IVES_T_CONTROL) * 1e-9;
    for (uint32_t run = 0; run < (uint32_t)c->n_runs; run++) {
        const struct ives_run_spec *spec = &c->specs[run];
        if (!ives_topic_in_run(c, IVES_T_CONTROL, (int)run))
            continue;
        struct controller_model *m = NULL;
        if (controller_model_create(&m, &controller_gains_of_case[spec->case_no - 1], spec->tau_ms * 1e-3,
                                    period_s, c->s.controller.u_max_n, err) < 0)
            return ives_err_prefix(err, "case %d: ", spec->case_no);
        int rc = controller_run_one(c, run, m, err);
        controller_model_free(m);
        if (rc != 0)
            return rc;
    }
    return 0;
}

int main(int argc, char **argv)
{
    static const struct ives_service_ops ops = {
        .self = IVES_S_CONTROLLER, .prepare = controller_prepare, .run = controller_run};
    return ives_service_main(argc, argv, &ops);
}
