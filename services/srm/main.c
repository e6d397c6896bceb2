/*
 * ives-srm: the switched reluctance in-wheel motor service (eqs. 1-9 and the
 * drive's speed loop, srm_model.c). At each SRM period boundary t_n it reads
 * the plant state stamped t_n (omega, v), integrates the drive over
 * [t_n, t_n + P] and publishes the block of torque and per-phase radial
 * numerators stamped t_n + P, which the plant applies over the next period.
 */
#include "ives_service.h"
#include "srm_model.h"

static int srm_run_one(struct ives_service_ctx *c, uint32_t run, struct srm_model *m,
                       struct ives_srm_block *blk, struct ives_err *err)
{
    const int64_t p = ives_topic_period_ns(&c->s, IVES_T_SRM_BLOCK);
    const double sub_s = c->x.substep_s;
    /* the drive is not yet energised: a zero block stamped 0 */
    *blk = (struct ives_srm_block){.t_ns = 0, .dt_s = sub_s, .count = c->x.srm_block_samples};
    int rc = ives_lab_put(c->lab, IVES_T_SRM_BLOCK, run, blk, err);
    for (int64_t t = 0; rc == 0 && t < c->x.n_steps * c->x.h_ns; t += p) {
        const struct ives_plant_msg *ps;
        rc = ives_lab_get(c->lab, IVES_T_PLANT_STATE, run, t, false, (const void **)&ps, err);
        if (rc != 0)
            break;
        if (srm_step(m, ps->st.omega_radps, ps->st.v_mps, t, t + p, sub_s, blk, err) < 0)
            return ives_err_prefix(err, "srm at t = %.6f s: ", t * 1e-9);
        blk->t_ns = t + p;
        rc = ives_lab_put(c->lab, IVES_T_SRM_BLOCK, run, blk, err);
    }
    return rc;
}

static int srm_run(struct ives_service_ctx *c, struct ives_err *err)
{
    static struct ives_srm_block blk;
    for (uint32_t run = 0; run < (uint32_t)c->n_runs; run++) {
        struct srm_model *m = NULL;
        if (srm_model_create(&m, &c->s.srm, c->s.run.speed_mps, 0, err) < 0)
            return -1;
        int rc = srm_run_one(c, run, m, &blk, err);
        srm_model_free(m);
        if (rc != 0)
            return rc;
    }
    return 0;
}

int main(int argc, char **argv)
{
    static const struct ives_service_ops ops = {.self = IVES_S_SRM, .run = srm_run};
    return ives_service_main(argc, argv, &ops);
}
