/*
 * controller_service: the controller component, the H-infinity state feedback u = sat(K x(t - tau))
 * (controller_model.c) of the ass_dvas runs. At each controller period
 * boundary t_n it reads the plant state and publishes u stamped t_n + P,
 * with the wall stamp of the state it came from. In lockstep the delay tau
 * is counted in controller periods of simulation time, as in ives-sim; in
 * real time the loop's delay is its real one, plus tau injected on the
 * control link (ives_lab_rt_run_begin). Runs without an active suspension
 * publish nothing.
 */
#include "controller_service.h"

#include <math.h>

#include "controller_model.h"
#include "ives_clock.h"
#include "ives_gains.h"
#include "ives_service.h"

struct controller_service {
    struct controller_gains gains[IVES_NCASES];
    struct controller_model *m;
    struct controller_delay_estimate est;  /* real time, a scheduled gain: what drives it */
};

static ives_return_t controller_init(struct ives_service_ctx *c, struct ives_err *err)
{
    struct controller_service *v = c->user;
    /* a deployment that gives the run's gains (ives-sim, ives-synth) has read
     * or designed them itself */
    if (c->given)
        return IVES_RC_OK;
    return ives_gains_load_cases(&c->s, v->gains, err);
}

static ives_return_t controller_run_begin(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct controller_service *v = c->user;
    const struct ives_run_spec *spec = &c->specs[run];
    if (!ives_topic_in_run(c, IVES_T_CONTROL, (int)run))
        return 0;
    double tau_s = c->realtime ? 0.0 : spec->tau_ms * 1e-3;
    const struct controller_gains *g = c->given ? c->given->gains : &v->gains[spec->case_no - 1];
    if (!g)
        return ives_err_set(err, "case %d is ass_dvas but the deployment gave no gains", spec->case_no);
    if (controller_model_create(&v->m, g, tau_s, c->period_ns * 1e-9, c->s.controller.u_max_n,
                                err) < 0)
        return ives_err_prefix(err, "case %d: ", spec->case_no);
    /* in real time a schedule follows the measured loop delay; it starts
     * from its most conservative design until it has measured enough */
    if (c->realtime && controller_model_scheduled(v->m)) {
        controller_estimate_init(&v->est, c->period_ns * 1e-9, g->schedule_tau_ms[g->n_schedule - 1]);
        controller_model_schedule(v->m, v->est.tau_ms);
    }
    return 0;
}

static ives_return_t controller_prologue(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct controller_service *v = c->user;
    if (!v->m)
        return 0;
    struct ives_control u = {.t_ns = 0, .u_n = 0.0, .u_raw_n = 0.0, .tau_sched_ms = -1.0};
    return ives_service_output(c, IVES_T_CONTROL, run, &u, NULL, err);
}

static ives_return_t controller_boundary(struct ives_service_ctx *c, uint32_t run, int64_t t_ns, struct ives_err *err)
{
    struct controller_service *v = c->user;
    struct controller_model *m = v->m;
    if (!m)
        return 0;
    const struct ives_plant_msg *ps;
    struct ives_lab_meta in;
    int rc = ives_service_input(c, IVES_T_PLANT_STATE, run, t_ns, (const void **)&ps, &in, err);
    if (rc != 0)
        return rc == IVES_RC_NONE ? 0 : rc;
    if (c->realtime && controller_model_scheduled(m)) {
        /* the loop delay of this period: the state's age now, plus the
         * actuation latency the plant reported with it (-1: none yet) */
        double loop_ms = in.act_latency_ns >= 0 ? (double)(ives_mono_ns() - in.wall_ns + in.act_latency_ns) * 1e-6 : NAN;
        double tau = controller_estimate_push(&v->est, loop_ms, c->period_ns * 1e-9);
        controller_model_schedule(m, tau);
        ives_hist_add(&c->tau_sched, (int64_t)llround(tau * 1e6));
    }
    struct ives_control u;
    int64_t stamp = t_ns + c->period_ns;
    if ((c->realtime ? controller_feedback(m, &ps->st, stamp, &u, err) : controller_step(m, &ps->st, stamp, &u, err)) < 0)
        return ives_err_prefix(err, "controller at t = %.6f s: ", t_ns * 1e-9);
    struct ives_lab_meta out = {.wall_ns = 0, .ref_wall_ns = in.wall_ns, .ref_t_ns = ps->st.t_ns, .tau_real_ns = -1};
    return ives_service_output(c, IVES_T_CONTROL, run, &u, &out, err);
}

static void controller_run_end(struct ives_service_ctx *c, uint32_t run)
{
    struct controller_service *v = c->user;
    (void)c;
    (void)run;
    controller_model_free(v->m);
    v->m = NULL;
}

const struct ives_component ives_controller_component = {
    .state_size = sizeof(struct controller_service),
    .self = IVES_S_CONTROLLER,
    .init = controller_init,
    .run_begin = controller_run_begin,
    .prologue = controller_prologue,
    .step = controller_boundary,
    .run_end = controller_run_end,
};
