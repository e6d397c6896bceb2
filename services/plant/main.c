/*
 * ives-plant: the quarter-car plant (eqs. 10, 19-21, plant_model.c, CVODE).
 * Every base step t_k it publishes its state stamped t_k (with the records of
 * the step that ended there), takes the SRM block, tyre block and control
 * visible at t_k, and integrates to t_k + h. It runs at the base step, so it
 * sets the pace of the lockstep.
 */
#include <stdlib.h>

#include "ives_service.h"
#include "plant_model.h"

static int plant_collect(void *user, const struct ives_plant_record *rec)
{
    struct ives_plant_msg *msg = user;
    if (msg->n_rec >= IVES_BLOCK_MAX)
        return -1;
    msg->rec[msg->n_rec++] = *rec;
    return 0;
}

static int plant_run_one(struct ives_service_ctx *c, uint32_t run, struct plant_model *m,
                         struct ives_plant_msg *msg, struct ives_err *err)
{
    const struct ives_scenario *s = &c->s;
    const bool controlled = ives_topic_in_run(c, IVES_T_CONTROL, (int)run);
    msg->n_rec = 0;
    for (int64_t k = 0;; k++) {
        const int64_t t = k * c->x.h_ns;
        plant_output(m, &msg->st);
        int rc = ives_lab_put(c->lab, IVES_T_PLANT_STATE, run, msg, err);
        msg->n_rec = 0;
        if (rc != 0 || k == c->x.n_steps)
            return rc;
        const struct ives_srm_block *srm;
        const struct ives_tire_block *tire;
        const struct ives_control *u = NULL;
        rc = ives_lab_get(c->lab, IVES_T_SRM_BLOCK, run, ives_topic_visible_stamp(s, IVES_T_SRM_BLOCK, t),
                          false, (const void **)&srm, err);
        if (rc == 0)
            rc = ives_lab_get(c->lab, IVES_T_TIRE_BLOCK, run,
                              ives_topic_visible_stamp(s, IVES_T_TIRE_BLOCK, t), false,
                              (const void **)&tire, err);
        if (rc == 0 && controlled)
            rc = ives_lab_get(c->lab, IVES_T_CONTROL, run, ives_topic_visible_stamp(s, IVES_T_CONTROL, t),
                              false, (const void **)&u, err);
        if (rc != 0)
            return rc;
        if (plant_step(m, srm, tire, u, t + c->x.h_ns, c->x.substep_s, plant_collect, msg, err) < 0)
            return ives_err_prefix(err, "plant at t = %.6f s: ", t * 1e-9);
    }
}

static int plant_run(struct ives_service_ctx *c, struct ives_err *err)
{
    static struct ives_plant_msg msg;
    for (uint32_t run = 0; run < (uint32_t)c->n_runs; run++) {
        const struct ives_run_spec *spec = &c->specs[run];
        struct plant_model *m = NULL;
        if (plant_model_create(&m, spec->structure, &c->s.plant, &c->s.wheel, spec->uemf,
                               c->s.srm.air_gap_m, ives_static_load(&c->s, spec->structure),
                               c->s.run.speed_mps, 0, err) < 0)
            return -1;
        int rc = plant_run_one(c, run, m, &msg, err);
        plant_model_free(m);
        if (rc != 0)
            return rc;
    }
    return 0;
}

int main(int argc, char **argv)
{
    static const struct ives_service_ops ops = {.self = IVES_S_PLANT, .run = plant_run};
    return ives_service_main(argc, argv, &ops);
}
