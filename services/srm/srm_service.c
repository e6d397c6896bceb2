/*
 * srm_service: the switched reluctance in-wheel motor component (eqs. 1-9 and the
 * drive's speed loop, srm_model.c). At each SRM period boundary t_n it reads
 * the plant state (omega, v), integrates the drive over [t_n, t_n + P] and
 * publishes the block of torque and per-phase radial numerators stamped
 * t_n + P, which the plant applies over the next period. In real time, a
 * period skipped after a deadline miss is still integrated (the drive's
 * state is continuous in time), but only the last block is published.
 */
#include "srm_service.h"

#include "ives_service.h"
#include "srm_model.h"

struct srm_service {
    struct srm_model *m;
    struct ives_srm_block blk;
    int64_t drive_ns;          /* how far the drive has been integrated */
};

static ives_return_t srm_run_begin(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct srm_service *v = c->user;
    (void)run;
    v->drive_ns = 0;
    return srm_model_create(&v->m, &c->s.srm, c->s.run.speed_mps, 0, err);
}

static ives_return_t srm_prologue(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct srm_service *v = c->user;
    /* the drive is not yet energised: a zero block stamped 0 */
    v->blk = (struct ives_srm_block){.t_ns = 0, .dt_s = c->x.substep_s, .count = c->x.srm_block_samples};
    return ives_service_output(c, IVES_T_SRM_BLOCK, run, &v->blk, NULL, err);
}

static ives_return_t srm_boundary(struct ives_service_ctx *c, uint32_t run, int64_t t_ns, struct ives_err *err)
{
    struct srm_service *v = c->user;
    const struct ives_plant_msg *ps;
    int rc = ives_service_input(c, IVES_T_PLANT_STATE, run, t_ns, (const void **)&ps, NULL, err);
    if (rc != 0)
        return rc == IVES_RC_NONE ? 0 : rc;
    /* periods skipped in real time: the drive runs through them at the held speed */
    for (; v->drive_ns < t_ns; v->drive_ns += c->period_ns)
        if (srm_step(v->m, ps->st.omega_radps, ps->st.v_mps, v->drive_ns, v->drive_ns + c->period_ns,
                     c->x.substep_s, &v->blk, err) < 0)
            return ives_err_prefix(err, "srm at t = %.6f s: ", v->drive_ns * 1e-9);
    if (srm_step(v->m, ps->st.omega_radps, ps->st.v_mps, t_ns, t_ns + c->period_ns, c->x.substep_s, &v->blk,
                 err) < 0)
        return ives_err_prefix(err, "srm at t = %.6f s: ", t_ns * 1e-9);
    v->drive_ns = t_ns + c->period_ns;
    v->blk.t_ns = t_ns + c->period_ns;
    return ives_service_output(c, IVES_T_SRM_BLOCK, run, &v->blk, NULL, err);
}

static void srm_run_end(struct ives_service_ctx *c, uint32_t run)
{
    struct srm_service *v = c->user;
    (void)c;
    (void)run;
    srm_model_free(v->m);
    v->m = NULL;
}

const struct ives_component ives_srm_component = {
    .state_size = sizeof(struct srm_service),
    .self = IVES_S_SRM,
    .run_begin = srm_run_begin,
    .prologue = srm_prologue,
    .step = srm_boundary,
    .run_end = srm_run_end,
};
