/*
 * recorder_csv: the per-topic CSV files of ives-recorder (recorder_csv.h).
 */
#include "recorder_csv.h"

#include <errno.h>
#include <string.h>

static const char *const recorder_csv_header[IVES_NTOPICS] = {
    [IVES_T_PLANT_STATE] = "run_index,t_s,x_m,v_mps,omega_radps,z_t_m,zdot_t_mps,ecc_m,"
                           "x22_1,x22_2,x22_3,x22_4,x22_5,x22_6,x22_7,x22_8,x22_9,records,"
                           "wall_ns,arrival_ns,tau_real_ns",
    [IVES_T_ROAD_WINDOW] = "run_index,t_s,x_m,z_m,wall_ns,arrival_ns",
    [IVES_T_SRM_BLOCK] = "run_index,t_s,sample_t_s,radial_1_nm,radial_2_nm,radial_3_nm,radial_4_nm,"
                         "torque_nm,i_ref_a,wall_ns,arrival_ns",
    [IVES_T_TIRE_BLOCK] = "run_index,t_s,sample_t_s,fz_n,dfz_dz_npm,dfz_dzdot_nspm,z_ref_m,"
                          "zdot_ref_mps,zr_m,mu_x,dmu_domega_sprad,dmu_dv_spm,omega_ref_radps,v_ref_mps,"
                          "wall_ns,arrival_ns",
    [IVES_T_CONTROL] = "run_index,t_s,u_n,u_raw_n,tau_sched_ms,wall_ns,arrival_ns,state_wall_ns,state_t_s",
};

int recorder_csv_open(struct recorder_csv *c, const char *dir, struct ives_err *err)
{
    memset(c, 0, sizeof *c);
    snprintf(c->dir, sizeof c->dir, "%s", dir);
    for (int t = 0; t < IVES_NTOPICS; t++) {
        char path[1200];
        snprintf(path, sizeof path, "%s/%s.csv", dir, ives_topic_name((enum ives_topic)t));
        c->fp[t] = fopen(path, "w");
        if (!c->fp[t])
            return ives_err_set(err, "%s: cannot write: %s", path, strerror(errno));
        fprintf(c->fp[t], "%s\n", recorder_csv_header[t]);
    }
    return 0;
}

int recorder_csv_write(struct recorder_csv *c, enum ives_topic t, uint32_t run_index,
                       const void *sample, const struct ives_lab_meta *meta, struct ives_err *err)
{
    FILE *fp = c->fp[t];
    if (!fp)
        return 0;
    char stamps[64];
    snprintf(stamps, sizeof stamps, ",%lld,%lld", (long long)meta->wall_ns, (long long)meta->arrival_ns);
    switch (t) {
    case IVES_T_PLANT_STATE: {
        const struct ives_plant_msg *m = sample;
        const struct ives_plant_state *p = &m->st;
        fprintf(fp, "%u,%.9f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", (unsigned)run_index, p->t_ns * 1e-9,
                p->x_m, p->v_mps, p->omega_radps, p->z_t_m, p->zdot_t_mps, p->ecc_m);
        for (int i = 0; i < IVES_NSTATE22; i++)
            fprintf(fp, ",%.9g", p->x22[i]);
        fprintf(fp, ",%d%s,%lld\n", m->n_rec, stamps, (long long)meta->tau_real_ns);
        break;
    }
    case IVES_T_ROAD_WINDOW: {
        const struct ives_road_window *w = sample;
        for (int i = 0; i < w->count; i++)
            fprintf(fp, "%u,%.9f,%.9g,%.9g%s\n", (unsigned)run_index, w->t_ns * 1e-9,
                    w->x0_m + i * w->dx_m, w->z_m[i], stamps);
        break;
    }
    case IVES_T_SRM_BLOCK: {
        const struct ives_srm_block *b = sample;
        for (int j = 0; j < b->count; j++)
            fprintf(fp, "%u,%.9f,%.9f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g%s\n", (unsigned)run_index,
                    b->t_ns * 1e-9, b->t_ns * 1e-9 + j * b->dt_s, b->radial_nm[j][0], b->radial_nm[j][1],
                    b->radial_nm[j][2], b->radial_nm[j][3], b->torque_nm[j], b->i_ref_a, stamps);
        break;
    }
    case IVES_T_TIRE_BLOCK: {
        const struct ives_tire_block *b = sample;
        for (int j = 0; j < b->count; j++)
            fprintf(fp, "%u,%.9f,%.9f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g%s\n",
                    (unsigned)run_index, b->t_ns * 1e-9, b->t_ns * 1e-9 + j * b->dt_s, b->fz_n[j],
                    b->dfz_dz[j], b->dfz_dzdot[j], b->z_ref_m[j], b->zdot_ref_mps[j], b->zr_m[j],
                    b->mu_x, b->dmu_domega, b->dmu_dv, b->omega_ref, b->v_ref, stamps);
        break;
    }
    case IVES_T_CONTROL: {
        const struct ives_control *u = sample;
        fprintf(fp, "%u,%.9f,%.9g,%.9g,%.9g%s,%lld,%.9f\n", (unsigned)run_index, u->t_ns * 1e-9, u->u_n,
                u->u_raw_n, u->tau_sched_ms, stamps, (long long)meta->ref_wall_ns, meta->ref_t_ns * 1e-9);
        break;
    }
    case IVES_NTOPICS:
        break;
    }
    if (ferror(fp))
        return ives_err_set(err, "%s/%s.csv: write failed: %s", c->dir, ives_topic_name(t), strerror(errno));
    return 0;
}

int recorder_csv_close(struct recorder_csv *c, struct ives_err *err)
{
    int rc = 0;
    for (int t = 0; t < IVES_NTOPICS; t++) {
        if (!c->fp[t])
            continue;
        if ((ferror(c->fp[t]) | fclose(c->fp[t])) != 0 && rc == 0)
            rc = ives_err_set(err, "%s/%s.csv: write failed: %s", c->dir,
                              ives_topic_name((enum ives_topic)t), strerror(errno));
        c->fp[t] = NULL;
    }
    return rc;
}
