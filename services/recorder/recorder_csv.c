/*
 * recorder_csv: the per-topic CSV files of ives-recorder (recorder_csv.h),
 * written in whole rows from a buffer of their own.
 */
#include "recorder_csv.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ives_file.h"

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

/* Writes what topic t holds: whole rows only, as they were appended. */
static int csv_flush(struct recorder_csv *c, int t, struct ives_err *err)
{
    if (ives_file_write_all(c->fd[t], c->buf[t], c->used[t]) < 0)
        return ives_err_set(err, "%s/%s.csv: write failed: %s", c->dir, ives_topic_name((enum ives_topic)t),
                            strerror(errno));
    c->used[t] = 0;
    return 0;
}

/* Appends one whole row (fmt ends with its newline) to topic t's buffer,
 * writing the buffer first when the row might not fit. */
__attribute__((format(printf, 4, 5)))
static int csv_row(struct recorder_csv *c, int t, struct ives_err *err, const char *fmt, ...)
{
    if (RECORDER_CSV_BUF - c->used[t] < RECORDER_CSV_ROW_MAX && csv_flush(c, t, err) < 0)
        return -1;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(c->buf[t] + c->used[t], RECORDER_CSV_ROW_MAX, fmt, ap);
    va_end(ap);
    if (n < 0 || n >= RECORDER_CSV_ROW_MAX)
        return ives_err_set(err, "%s/%s.csv: a row longer than %d bytes", c->dir,
                            ives_topic_name((enum ives_topic)t), RECORDER_CSV_ROW_MAX);
    c->used[t] += (size_t)n;
    return 0;
}

static void csv_release(struct recorder_csv *c)
{
    for (int t = 0; t < IVES_NTOPICS; t++) {
        if (c->fd[t] >= 0)
            close(c->fd[t]);
        c->fd[t] = -1;
        free(c->buf[t]);
        c->buf[t] = NULL;
    }
}

int recorder_csv_open(struct recorder_csv *c, const char *dir, struct ives_err *err)
{
    memset(c, 0, sizeof *c);
    for (int t = 0; t < IVES_NTOPICS; t++)
        c->fd[t] = -1;
    snprintf(c->dir, sizeof c->dir, "%s", dir);
    struct stat st;
    if (lstat(dir, &st) != 0 || !S_ISDIR(st.st_mode))
        return ives_err_set(err, "%s: is not a folder of its own (a symlink or another file is refused)", dir);
    for (int t = 0; t < IVES_NTOPICS; t++) {
        char path[1200];
        snprintf(path, sizeof path, "%s/%s.csv", dir, ives_topic_name((enum ives_topic)t));
        c->buf[t] = malloc(RECORDER_CSV_BUF);
        c->fd[t] = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (c->fd[t] < 0 || !c->buf[t]) {
            ives_err_set(err, "%s: cannot write: %s", path, c->buf[t] ? strerror(errno) : "out of memory");
            goto out_release;
        }
        if (csv_row(c, t, err, "%s\n", recorder_csv_header[t]) < 0 || csv_flush(c, t, err) < 0)
            goto out_release;
    }
    return 0;
out_release:
    csv_release(c);
    return -1;
}

int recorder_csv_write(struct recorder_csv *c, enum ives_topic t, uint32_t run_index,
                       const void *sample, const struct ives_lab_meta *meta, struct ives_err *err)
{
    if (c->fd[t] < 0)
        return 0;
    char stamps[64];
    snprintf(stamps, sizeof stamps, ",%lld,%lld", (long long)meta->wall_ns, (long long)meta->arrival_ns);
    switch (t) {
    case IVES_T_PLANT_STATE: {
        const struct ives_plant_msg *m = sample;
        const struct ives_plant_state *p = &m->st;
        char x22[IVES_NSTATE22 * 24 + 1];
        size_t used = 0;
        for (int i = 0; i < IVES_NSTATE22; i++)
            used += (size_t)snprintf(x22 + used, sizeof x22 - used, ",%.9g", p->x22[i]);
        return csv_row(c, t, err, "%u,%.9f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g%s,%d%s,%lld\n", (unsigned)run_index,
                       p->t_ns * 1e-9, p->x_m, p->v_mps, p->omega_radps, p->z_t_m, p->zdot_t_mps, p->ecc_m, x22,
                       m->n_rec, stamps, (long long)meta->tau_real_ns);
    }
    case IVES_T_ROAD_WINDOW: {
        const struct ives_road_window *w = sample;
        for (int i = 0; i < w->count; i++)
            if (csv_row(c, t, err, "%u,%.9f,%.9g,%.9g%s\n", (unsigned)run_index, w->t_ns * 1e-9,
                        w->x0_m + i * w->dx_m, w->z_m[i], stamps) < 0)
                return -1;
        return 0;
    }
    case IVES_T_SRM_BLOCK: {
        const struct ives_srm_block *b = sample;
        for (int j = 0; j < b->count; j++)
            if (csv_row(c, t, err, "%u,%.9f,%.9f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g%s\n", (unsigned)run_index,
                        b->t_ns * 1e-9, b->t_ns * 1e-9 + j * b->dt_s, b->radial_nm[j][0], b->radial_nm[j][1],
                        b->radial_nm[j][2], b->radial_nm[j][3], b->torque_nm[j], b->i_ref_a, stamps) < 0)
                return -1;
        return 0;
    }
    case IVES_T_TIRE_BLOCK: {
        const struct ives_tire_block *b = sample;
        for (int j = 0; j < b->count; j++)
            if (csv_row(c, t, err, "%u,%.9f,%.9f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g%s\n",
                        (unsigned)run_index, b->t_ns * 1e-9, b->t_ns * 1e-9 + j * b->dt_s, b->fz_n[j],
                        b->dfz_dz[j], b->dfz_dzdot[j], b->z_ref_m[j], b->zdot_ref_mps[j], b->zr_m[j],
                        b->mu_x, b->dmu_domega, b->dmu_dv, b->omega_ref, b->v_ref, stamps) < 0)
                return -1;
        return 0;
    }
    case IVES_T_CONTROL: {
        const struct ives_control *u = sample;
        return csv_row(c, t, err, "%u,%.9f,%.9g,%.9g,%.9g%s,%lld,%.9f\n", (unsigned)run_index, u->t_ns * 1e-9,
                       u->u_n, u->u_raw_n, u->tau_sched_ms, stamps, (long long)meta->ref_wall_ns,
                       meta->ref_t_ns * 1e-9);
    }
    case IVES_NTOPICS:
        break;
    }
    return 0;
}

int recorder_csv_close(struct recorder_csv *c, struct ives_err *err)
{
    int rc = 0;
    for (int t = 0; t < IVES_NTOPICS; t++) {
        if (c->fd[t] < 0)
            continue;
        if (csv_flush(c, t, rc == 0 ? err : NULL) < 0)
            rc = -1;
        if (close(c->fd[t]) != 0 && rc == 0)
            rc = ives_err_set(err, "%s/%s.csv: write failed: %s", c->dir, ives_topic_name((enum ives_topic)t),
                              strerror(errno));
        c->fd[t] = -1;
    }
    csv_release(c);
    return rc;
}
