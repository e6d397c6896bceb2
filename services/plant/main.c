/*
 * ives-plant: the quarter-car plant (eqs. 10, 19-21, plant_model.c, CVODE).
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
 */
#include <stdlib.h>

#include "ives_clock.h"
#include "ives_service.h"
#include "plant_model.h"

struct plant_service {
    struct plant_model *m;
    struct ives_plant_msg msg;   /* the state to publish, with the records since the last */
    bool controlled;
    int64_t published_ns;        /* stamp of the last state published */
    int64_t tau_ns;              /* the loop delay of the step just integrated, -1: none */
    int64_t act_ns;              /* of it, the command's application minus its wall stamp, -1: none */
};

static struct plant_service plant_service;

static int plant_collect(void *user, const struct ives_plant_record *rec)
{
    struct ives_plant_msg *msg = user;
    if (msg->n_rec >= IVES_BLOCK_MAX)
        return -1;
    msg->rec[msg->n_rec++] = *rec;
    return 0;
}

static int plant_run_begin(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct plant_service *v = &plant_service;
    const struct ives_run_spec *spec = &c->specs[run];
    v->controlled = ives_topic_in_run(c, IVES_T_CONTROL, (int)run);
    v->msg.n_rec = 0;
    v->tau_ns = v->act_ns = -1;
    if (plant_model_create(&v->m, spec->structure, &c->s.plant, &c->s.wheel, spec->uemf, c->s.srm.air_gap_m,
                           ives_static_load(&c->s, spec->structure), c->s.run.speed_mps, 0, err) < 0)
        return -1;
    plant_model_hold_inputs(v->m, c->realtime);
    return 0;
}

/* Publishes the state at the plant's time, with the records since the last. */
static int plant_publish(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct plant_service *v = &plant_service;
    plant_output(v->m, &v->msg.st);
    struct ives_lab_meta meta = {.wall_ns = 0, .ref_wall_ns = -1, .ref_t_ns = -1, .tau_real_ns = v->tau_ns,
                                 .act_latency_ns = v->act_ns};
    int rc = ives_lab_put(c->lab, IVES_T_PLANT_STATE, run, &v->msg, &meta, err);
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

/* The inputs visible at the plant's time. */
static int plant_inputs(struct ives_service_ctx *c, uint32_t run, struct plant_inputs *in, struct ives_err *err)
{
    int64_t t = plant_output_time(plant_service.m);
    in->u = NULL;
    int rc = ives_service_input(c, IVES_T_SRM_BLOCK, run, t, (const void **)&in->srm, NULL, err);
    if (rc == 0)
        rc = ives_service_input(c, IVES_T_TIRE_BLOCK, run, t, (const void **)&in->tire, NULL, err);
    if (rc == 0 && plant_service.controlled)
        rc = ives_service_input(c, IVES_T_CONTROL, run, t, (const void **)&in->u, &in->um, err);
    return rc;
}

static int plant_prologue(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    plant_service.tau_ns = plant_service.act_ns = -1;
    int rc = plant_publish(c, run, err);
    if (rc != 0 || !c->realtime)
        return rc;
    /* in real time the run starts only once its first inputs are here, and
     * the state stamped 0 is sampled again at the start, so that its wall
     * stamp is the start's, not the barrier's */
    struct plant_inputs in;
    rc = plant_inputs(c, run, &in, err);
    plant_service.published_ns = -1;
    return rc;
}

/* One base step from the plant's time: publish its state if not yet, take
 * the inputs, measure the loop delay, integrate. */
static int plant_one_step(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct plant_service *v = &plant_service;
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

static int plant_boundary(struct ives_service_ctx *c, uint32_t run, int64_t t_ns, struct ives_err *err)
{
    /* in lockstep the plant is always at t_ns; in real time it may be behind
     * after a miss, and integrates the steps whose slots went by */
    int rc = 0;
    while (rc == 0 && plant_output_time(plant_service.m) <= t_ns)
        rc = plant_one_step(c, run, err);
    return rc;
}

static int plant_epilogue(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    const int64_t end = c->x.n_steps * c->x.h_ns;
    int rc = 0;
    while (rc == 0 && plant_output_time(plant_service.m) < end)
        rc = plant_one_step(c, run, err);
    return rc == 0 ? plant_publish(c, run, err) : rc;
}

static void plant_run_end(struct ives_service_ctx *c, uint32_t run)
{
    (void)c;
    (void)run;
    plant_model_free(plant_service.m);
    plant_service.m = NULL;
}

int main(int argc, char **argv)
{
    static const struct ives_service_ops ops = {.self = IVES_S_PLANT,
                                                .run_begin = plant_run_begin,
                                                .prologue = plant_prologue,
                                                .boundary = plant_boundary,
                                                .epilogue = plant_epilogue,
                                                .run_end = plant_run_end};
    return ives_service_main(argc, argv, &ops);
}
