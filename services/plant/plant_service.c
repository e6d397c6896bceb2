/*
 * plant_service: the quarter-car plant component (eqs. 10, 19-21, plant_model.c, SUNDIALS).
 * At every base step t_k it publishes its state stamped t_k (with the
 * records of the step that ended there), takes the SRM block, tyre block and
 * control visible at t_k, and integrates to t_k + h. It runs at the base
 * step, so it sets the pace of the lockstep, and in real time it chooses the
 * common start. In real time it integrates step k in the wall-clock slot of
 * step k: the state is sampled (published) at the slot's start, the newest
 * inputs are applied, and the loop delay of the command is measured,
 * tau_real = now - (the wall stamp of the state it was computed from).
 * After a deadline miss the steps whose slots went by are integrated in the
 * next slot, so that simulation time stays locked to the wall clock.
 * Every command is clamped to controller.u_max_n (plant_model.c). In real
 * time a command older than its bound (realtime.stale_periods controller
 * periods plus the delay injected on it, from the state it was computed
 * from) is never applied, and is counted; a controller that gives no
 * applicable command for 3 of its periods (realtime.passive_after_periods)
 * leaves the plant passive (u = 0) until an applicable command comes: the
 * run goes on.
 */
#include "plant_service.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "ives_clock.h"
#include "ives_latency.h"
#include "ives_service.h"
#include "plant_model.h"

struct plant_service {
    struct plant_model *m;
    struct ives_plant_msg msg;   /* the state to publish, with the records since the last */
    bool controlled;
    int64_t published_ns;        /* stamp of the last state published */
    int64_t tau_ns;              /* the loop delay of the step just integrated, -1: none */
    int64_t act_ns;              /* of it, the command's application minus its wall stamp, -1: none */
    /* real time: the watch on the commands */
    int64_t outage_after_ns;     /* no fresh command for this long: passive (realtime.passive_after_periods) */
    int64_t fresh_ns;            /* when the newest applicable command was handed over (CLOCK_MONOTONIC), -1: not yet */
    int64_t refused_stamp;       /* the stamp of the last command counted as refused, INT64_MIN: none */
    bool stepped;                /* past the step in the delay injected on the control link */
    bool lost;                   /* the controller was lost before the run: passive from its start */
    bool passive;
    struct ives_actuation out;   /* the outages of the run */
};

/* Outages logged per run; later ones are counted only. */
#define PLANT_OUTAGES_LOGGED 10

static int plant_collect(void *user, const struct ives_plant_record *rec)
{
    struct ives_plant_msg *msg = user;
    if (msg->n_rec >= IVES_BLOCK_MAX)
        return -1;
    msg->rec[msg->n_rec++] = *rec;
    return 0;
}

static ives_return_t plant_run_begin(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct plant_service *v = c->user;
    const struct ives_run_spec *spec = &c->specs[run];
    v->controlled = ives_topic_in_run(c, IVES_T_CONTROL, (int)run);
    v->msg.n_rec = 0;
    v->tau_ns = v->act_ns = -1;
    v->outage_after_ns = (int64_t)c->s.realtime.passive_after_periods *
                         ives_service_period_steps(&c->s, IVES_S_CONTROLLER) * c->x.h_ns;
    v->fresh_ns = -1;
    v->refused_stamp = INT64_MIN;
    v->stepped = v->lost = v->passive = false;
    if (plant_model_create(&v->m, spec->structure, &c->s.plant, &c->s.wheel, spec->uemf, c->s.srm.air_gap_m,
                           ives_static_load(&c->s, spec->structure), c->s.run.speed_mps, 0, err) < 0)
        return -1;
    plant_model_hold_inputs(v->m, c->realtime);
    plant_model_limit_control(v->m, c->s.controller.u_max_n);
    plant_actuation(v->m, &v->out);
    return 0;
}

/* Publishes the state at the plant's time, with the records since the last. */
static int plant_publish(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct plant_service *v = c->user;
    plant_output(v->m, &v->msg.st);
    /* the model counts the commands, the service the outages */
    v->out.applied = v->msg.st.act.applied;
    v->out.clamped = v->msg.st.act.clamped;
    v->msg.st.act = v->out;
    struct ives_lab_meta meta = {.wall_ns = 0, .ref_wall_ns = -1, .ref_t_ns = -1, .tau_real_ns = v->tau_ns,
                                 .act_latency_ns = v->act_ns};
    int rc = ives_service_output(c, IVES_T_PLANT_STATE, run, &v->msg, &meta, err);
    v->msg.n_rec = 0;
    v->published_ns = v->msg.st.t_ns;
    return rc;
}

/* What the plant takes in a step: u NULL in runs without control. */
struct plant_inputs {
    const struct ives_srm_block *srm;
    const struct ives_tire_block *tire;
    const struct ives_control *u;
    struct ives_lab_meta um;     /* the command's stamps */
};

/*
 * Real time: whether the step at t applies the newest command (*apply).
 * A command is applicable while it is no older than its bound: the
 * staleness bound (realtime.stale_periods controller periods) plus the
 * delay injected on it, measured from the state it was computed from
 * (ives_lab_rt_peek). So a command that a controller computed, after a
 * pause of its own, from the state it had before the pause is never
 * applied; it is counted once as refused. A command is fresh when an
 * applicable one was handed over within the last
 * realtime.passive_after_periods (default 3) controller periods. The first
 * ones are awaited from the run's start, and after a step in the delay
 * injected on the control link from the step's instant, each plus the delay
 * injected then: a delay the scenario asks for is not the controller's
 * silence. Without one the plant applies u = 0, the passive DVAS, and
 * control resumes only on an applicable command. The wall clock judges the
 * silence, not the step's simulation time, so that steps the plant
 * integrates late (after a miss of its own) do not count as the
 * controller's silence, nor does a silence the plant saw only because it
 * was late itself; and it is judged before the command is read, so that a
 * command not applied is not counted as a stale use either.
 */
static int plant_watch_commands(struct ives_service_ctx *c, uint32_t run, int64_t t, bool *apply,
                                struct ives_err *err)
{
    struct plant_service *v = c->user;
    struct ives_actuation *a = &v->out;
    const struct ives_link_latency *lat = &c->s.latency.link[IVES_LINK_CONTROL];
    const double tau_ms = c->specs[run].tau_ms;
    if (v->fresh_ns < 0)
        v->fresh_ns = v->lost ? c->t0_ns - v->outage_after_ns
                              : c->t0_ns + (int64_t)llround(ives_latency_base_ms(lat, tau_ms, 0) * 1e6);
    if (!v->stepped && lat->step_ms > 0.0 && t >= lat->step_at_ns) {
        v->stepped = true;
        int64_t awaited = c->t0_ns + lat->step_at_ns +
                          (int64_t)llround(ives_latency_base_ms(lat, tau_ms, lat->step_at_ns) * 1e6);
        if (!v->lost && awaited > v->fresh_ns)
            v->fresh_ns = awaited;
    }
    struct ives_lab_meta newest;
    int64_t stamp = 0;
    bool stale = false;
    int rc = ives_service_peek(c, IVES_T_CONTROL, run, t, &newest, &stamp, &stale, err);
    if (rc < 0)
        return -1;
    const bool applicable = rc == 0 && !stale;
    if (rc == 0 && stale && stamp != v->refused_stamp) {
        a->stale++;
        v->refused_stamp = stamp;
    }
    if (applicable && newest.release_ns > v->fresh_ns)
        v->fresh_ns = newest.release_ns;
    /* A plant that is itself late (descheduled, or catching up after a
     * miss) cannot tell the controller's silence from its own: its receive
     * thread stalled with it and has not handed over what arrived meanwhile.
     * It gives the controller 2 more of its own periods then (a longer grace
     * would hold a dead controller's last command longer). */
    const int64_t now = ives_mono_ns();
    const bool late = now > c->t0_ns + t + 2 * c->period_ns;
    const int64_t silence = now - v->fresh_ns;
    bool passive = v->passive ? silence >= v->outage_after_ns
                              : silence >= v->outage_after_ns + (late ? 2 * c->period_ns : 0);
    if (passive && !v->passive) {
        a->outages++;
        a->outage_start_ns = t;
        a->outage_end_ns = -1;
        if (a->outages <= PLANT_OUTAGES_LOGGED)
            fprintf(c->log, "ives-plant: run %u: %s: passive (u = 0) from t = %.6f s (outage %u)%s\n",
                    (unsigned)run, v->lost ? "the controller is lost" : "no fresh command for realtime.passive_after_periods controller periods",
                    t * 1e-9, (unsigned)a->outages,
                    a->outages == PLANT_OUTAGES_LOGGED ? "; later outages are counted, not logged" : "");
    } else if (!passive && v->passive) {
        a->outage_end_ns = t;
        if (a->outages <= PLANT_OUTAGES_LOGGED)
            fprintf(c->log, "ives-plant: run %u: fresh commands again: control resumes at t = %.6f s, after %.3f s "
                    "passive (outage %u)\n", (unsigned)run, t * 1e-9, (t - a->outage_start_ns) * 1e-9,
                    (unsigned)a->outages);
    }
    v->passive = passive;
    if (passive)
        a->passive_ns += c->x.h_ns;
    *apply = !passive && applicable;
    return 0;
}

/* The inputs visible at the plant's time; in real time no command while
 * the controller is silent, nor one past its bound. */
static int plant_inputs(struct ives_service_ctx *c, uint32_t run, struct plant_inputs *in, struct ives_err *err)
{
    struct plant_service *v = c->user;
    int64_t t = plant_output_time(v->m);
    in->u = NULL;
    int rc = ives_service_input(c, IVES_T_SRM_BLOCK, run, t, (const void **)&in->srm, NULL, err);
    if (rc == 0)
        rc = ives_service_input(c, IVES_T_TIRE_BLOCK, run, t, (const void **)&in->tire, NULL, err);
    if (rc != 0 || !v->controlled)
        return rc;
    if (c->realtime && !c->in_prologue) {
        bool apply = false;
        rc = plant_watch_commands(c, run, t, &apply, err);
        if (rc != 0 || !apply)
            return rc;
    }
    rc = ives_service_input(c, IVES_T_CONTROL, run, t, (const void **)&in->u, &in->um, err);
    /* real time: no command of this run, as the controller was lost */
    if (rc == IVES_RC_NONE) {
        in->u = NULL;
        rc = 0;
    }
    return rc;
}

static ives_return_t plant_prologue(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct plant_service *v = c->user;
    v->tau_ns = v->act_ns = -1;
    int rc = plant_publish(c, run, err);
    if (rc != 0 || !c->realtime)
        return rc;
    /* in real time the run starts only once its first inputs are here, and
     * the state stamped 0 is sampled again at the start, so that its wall
     * stamp is the start's, not the barrier's */
    struct plant_inputs in;
    rc = plant_inputs(c, run, &in, err);
    v->published_ns = -1;
    v->lost = v->controlled && !in.u;
    return rc;
}

/* One base step from the plant's time: publish its state if not yet, take
 * the inputs, measure the loop delay, integrate. */
static int plant_one_step(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct plant_service *v = c->user;
    int64_t t = plant_output_time(v->m);
    int rc = 0;
    if (v->published_ns != t && (rc = plant_publish(c, run, err)) != 0)
        return rc;
    struct plant_inputs in;
    rc = plant_inputs(c, run, &in, err);
    if (rc != 0)
        return rc;
    v->tau_ns = v->act_ns = -1;
    /* a command computed from the state exchanged at the start barrier
     * (sampled before the common start) has the barrier's age, not the
     * loop's: it is not counted */
    if (c->realtime && in.u && in.um.ref_wall_ns >= c->t0_ns) {
        int64_t now = ives_mono_ns();
        v->tau_ns = now - in.um.ref_wall_ns;
        v->act_ns = now - in.um.wall_ns;
        ives_hist_add(&c->tau, v->tau_ns);
    }
    if (plant_step(v->m, in.srm, in.tire, in.u, t + c->x.h_ns, c->x.substep_s, plant_collect, &v->msg, err) < 0)
        return ives_err_prefix(err, "plant at t = %.6f s: ", t * 1e-9);
    return 0;
}

static ives_return_t plant_boundary(struct ives_service_ctx *c, uint32_t run, int64_t t_ns, struct ives_err *err)
{
    struct plant_service *v = c->user;
    /* in lockstep the plant is always at t_ns; in real time it may be behind
     * after a miss, and integrates the steps whose slots went by */
    int rc = 0;
    if (c->realtime && t_ns == 0)
        fprintf(c->log, "ives-plant: run %u (case %d) started: t = 0 s at the common start\n", (unsigned)run,
                c->specs[run].case_no);
    while (rc == 0 && plant_output_time(v->m) <= t_ns)
        rc = plant_one_step(c, run, err);
    return rc;
}

static ives_return_t plant_epilogue(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct plant_service *v = c->user;
    const int64_t end = c->x.n_steps * c->x.h_ns;
    int rc = 0;
    while (rc == 0 && plant_output_time(v->m) < end)
        rc = plant_one_step(c, run, err);
    return rc == 0 ? plant_publish(c, run, err) : rc;
}

static void plant_run_end(struct ives_service_ctx *c, uint32_t run)
{
    struct plant_service *v = c->user;
    (void)c;
    (void)run;
    plant_model_free(v->m);
    v->m = NULL;
}

static long plant_internal_steps(const struct ives_service_ctx *c)
{
    const struct plant_service *v = c->user;
    long steps = 0, rhs, jac;
    if (v->m)
        plant_stats(v->m, &steps, &rhs, &jac);
    return steps;
}

const struct ives_component ives_plant_component = {
    .state_size = sizeof(struct plant_service),
    .self = IVES_S_PLANT,
    .run_begin = plant_run_begin,
    .prologue = plant_prologue,
    .step = plant_boundary,
    .epilogue = plant_epilogue,
    .run_end = plant_run_end,
    .internal_steps = plant_internal_steps,
};
