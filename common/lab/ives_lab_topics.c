/*
 * ives_lab_topics: the lab's five data topics (docs/topics.md) and their
 * conversions between idl/ives.idl and common/ives_signals.h. Every arrived
 * sample is checked here: sizes within the block limits, every number
 * finite. Units are those of the IDL comments (SI).
 */
#include "ives_lab_topics.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* Fails naming the first non-finite value of v[0..n). */
static int check_finite(const double *v, size_t n, const char *field, struct ives_err *err)
{
    for (size_t i = 0; i < n; i++)
        if (!ives_finite(v[i]))
            return n == 1 ? ives_err_set(err, "%s is %g", field, v[i])
                          : ives_err_set(err, "%s[%zu] is %g", field, i, v[i]);
    return 0;
}

static int check_count(uint32_t len, uint32_t max, const char *field, struct ives_err *err)
{
    if (len > max)
        return ives_err_set(err, "%s has %u samples, more than %u", field, (unsigned)len, (unsigned)max);
    return 0;
}

#define CHECK1(v, name) \
    do { if (check_finite(&(v), 1, name, err) < 0) return -1; } while (0)

/* plant_state ---------------------------------------------------------- */

/* The account must be one the plant can have kept: a clamped command was
 * applied, and an outage has a start, ends after it, and took time. */
static int plant_check_actuation(const struct ives_actuation *a, struct ives_err *err)
{
    if (a->clamped > a->applied)
        return ives_err_set(err, "commands_clamped %llu exceeds commands_applied %llu",
                            (unsigned long long)a->clamped, (unsigned long long)a->applied);
    if (a->outages == 0 ? a->passive_ns != 0
                        : a->outage_start_ns < 0 || (a->outage_end_ns != -1 && a->outage_end_ns <= a->outage_start_ns) ||
                              a->passive_ns <= 0)
        return ives_err_set(err, "outages %u, outage_start_ns %lld, outage_end_ns %lld, passive_ns %lld: "
                            "not an account of outages", (unsigned)a->outages, (long long)a->outage_start_ns,
                            (long long)a->outage_end_ns, (long long)a->passive_ns);
    return 0;
}

static int plant_to_mem(const void *idl, void *mem, struct ives_err *err)
{
    const ives_PlantState *m = idl;
    struct ives_plant_msg *o = mem;
    if (check_count(m->records._length, IVES_BLOCK_MAX, "records", err) < 0)
        return -1;
    o->st.t_ns = m->t_ns;
    o->st.x_m = m->x_m;
    o->st.v_mps = m->v_mps;
    o->st.omega_radps = m->omega_radps;
    o->st.z_t_m = m->z_t_m;
    o->st.zdot_t_mps = m->zdot_t_mps;
    o->st.ecc_m = m->ecc_m;
    memcpy(o->st.x22, m->x22, sizeof o->st.x22);
    CHECK1(o->st.x_m, "x_m");
    CHECK1(o->st.v_mps, "v_mps");
    CHECK1(o->st.omega_radps, "omega_radps");
    CHECK1(o->st.z_t_m, "z_t_m");
    CHECK1(o->st.zdot_t_mps, "zdot_t_mps");
    CHECK1(o->st.ecc_m, "ecc_m");
    if (check_finite(o->st.x22, IVES_NSTATE22, "x22", err) < 0)
        return -1;
    o->st.act = (struct ives_actuation){.applied = m->commands_applied, .clamped = m->commands_clamped,
                                        .outages = m->outages, .outage_start_ns = m->outage_start_ns,
                                        .outage_end_ns = m->outage_end_ns, .passive_ns = m->passive_ns,
                                        .stale = m->commands_stale};
    if (plant_check_actuation(&o->st.act, err) < 0)
        return -1;
    o->n_rec = (int)m->records._length;
    for (int i = 0; i < o->n_rec; i++) {
        const ives_PlantRecord *r = &m->records._buffer[i];
        struct ives_plant_record *d = &o->rec[i];
        *d = (struct ives_plant_record){
            .t_s = r->t_s, .sma = r->sma_mps2, .rs = r->rs_m, .td = r->td_m, .ecc = r->ecc_m,
            .u_n = r->u_n, .ftz_n = r->ftz_n, .fu_n = r->fu_n, .fx_n = r->fx_n,
            .torque_nm = r->torque_nm, .omega_radps = r->omega_radps, .v_mps = r->v_mps,
            .zr_m = r->zr_m};
        const double v[] = {d->t_s, d->sma, d->rs, d->td, d->ecc, d->u_n, d->ftz_n, d->fu_n,
                            d->fx_n, d->torque_nm, d->omega_radps, d->v_mps, d->zr_m};
        if (check_finite(v, sizeof v / sizeof v[0], "records", err) < 0)
            return -1;
    }
    return 0;
}

static void plant_to_idl(const void *mem, void *idl, void *scratch)
{
    const struct ives_plant_msg *o = mem;
    ives_PlantState *m = idl;
    ives_PlantRecord *buf = scratch;
    m->t_ns = o->st.t_ns;
    m->x_m = o->st.x_m;
    m->v_mps = o->st.v_mps;
    m->omega_radps = o->st.omega_radps;
    m->z_t_m = o->st.z_t_m;
    m->zdot_t_mps = o->st.zdot_t_mps;
    m->ecc_m = o->st.ecc_m;
    memcpy(m->x22, o->st.x22, sizeof m->x22);
    m->commands_applied = o->st.act.applied;
    m->commands_clamped = o->st.act.clamped;
    m->outages = o->st.act.outages;
    m->outage_start_ns = o->st.act.outage_start_ns;
    m->outage_end_ns = o->st.act.outage_end_ns;
    m->passive_ns = o->st.act.passive_ns;
    m->commands_stale = o->st.act.stale;
    for (int i = 0; i < o->n_rec; i++) {
        const struct ives_plant_record *r = &o->rec[i];
        buf[i] = (ives_PlantRecord){
            .t_s = r->t_s, .sma_mps2 = r->sma, .rs_m = r->rs, .td_m = r->td, .ecc_m = r->ecc,
            .u_n = r->u_n, .ftz_n = r->ftz_n, .fu_n = r->fu_n, .fx_n = r->fx_n,
            .torque_nm = r->torque_nm, .omega_radps = r->omega_radps, .v_mps = r->v_mps,
            .zr_m = r->zr_m};
    }
    m->records = (dds_sequence_ives_PlantRecord){
        ._maximum = (uint32_t)o->n_rec, ._length = (uint32_t)o->n_rec, ._buffer = buf, ._release = false};
}

static int64_t plant_t_ns(const void *mem) { return ((const struct ives_plant_msg *)mem)->st.t_ns; }

/* road_window --------------------------------------------------------- */

static int road_to_mem(const void *idl, void *mem, struct ives_err *err)
{
    const ives_RoadWindow *m = idl;
    struct ives_road_window *o = mem;
    if (check_count(m->z_m._length, IVES_ROAD_WINDOW_MAX, "z_m", err) < 0)
        return -1;
    o->t_ns = m->t_ns;
    o->x0_m = m->x0_m;
    o->dx_m = m->dx_m;
    o->count = (int)m->z_m._length;
    CHECK1(o->x0_m, "x0_m");
    CHECK1(o->dx_m, "dx_m");
    if (!(o->dx_m > 0.0))
        return ives_err_set(err, "dx_m is %g, not positive", o->dx_m);
    memcpy(o->z_m, m->z_m._buffer, (size_t)o->count * sizeof o->z_m[0]);
    return check_finite(o->z_m, (size_t)o->count, "z_m", err);
}

static void road_to_idl(const void *mem, void *idl, void *scratch)
{
    const struct ives_road_window *o = mem;
    ives_RoadWindow *m = idl;
    double *buf = scratch;
    m->t_ns = o->t_ns;
    m->x0_m = o->x0_m;
    m->dx_m = o->dx_m;
    memcpy(buf, o->z_m, (size_t)o->count * sizeof buf[0]);
    m->z_m = (dds_sequence_double){
        ._maximum = (uint32_t)o->count, ._length = (uint32_t)o->count, ._buffer = buf, ._release = false};
}

static int64_t road_t_ns(const void *mem) { return ((const struct ives_road_window *)mem)->t_ns; }

/* srm_block ------------------------------------------------------------ */

static int srm_to_mem(const void *idl, void *mem, struct ives_err *err)
{
    const ives_SrmBlock *m = idl;
    struct ives_srm_block *o = mem;
    if (check_count(m->samples._length, IVES_BLOCK_MAX, "samples", err) < 0)
        return -1;
    o->t_ns = m->t_ns;
    o->dt_s = m->dt_s;
    o->i_ref_a = m->i_ref_a;
    o->count = (int)m->samples._length;
    CHECK1(o->dt_s, "dt_s");
    CHECK1(o->i_ref_a, "i_ref_a");
    if (!(o->dt_s > 0.0))
        return ives_err_set(err, "dt_s is %g, not positive", o->dt_s);
    for (int j = 0; j < o->count; j++) {
        memcpy(o->radial_nm[j], m->samples._buffer[j].radial_nm, sizeof o->radial_nm[j]);
        o->torque_nm[j] = m->samples._buffer[j].torque_nm;
        if (check_finite(o->radial_nm[j], IVES_NPHASE, "samples.radial_nm", err) < 0)
            return -1;
    }
    return check_finite(o->torque_nm, (size_t)o->count, "samples.torque_nm", err);
}

static void srm_to_idl(const void *mem, void *idl, void *scratch)
{
    const struct ives_srm_block *o = mem;
    ives_SrmBlock *m = idl;
    ives_SrmSample *buf = scratch;
    m->t_ns = o->t_ns;
    m->dt_s = o->dt_s;
    m->i_ref_a = o->i_ref_a;
    for (int j = 0; j < o->count; j++) {
        memcpy(buf[j].radial_nm, o->radial_nm[j], sizeof buf[j].radial_nm);
        buf[j].torque_nm = o->torque_nm[j];
    }
    m->samples = (dds_sequence_ives_SrmSample){
        ._maximum = (uint32_t)o->count, ._length = (uint32_t)o->count, ._buffer = buf, ._release = false};
}

static int64_t srm_t_ns(const void *mem) { return ((const struct ives_srm_block *)mem)->t_ns; }

/* tire_block ----------------------------------------------------------- */

static int tire_to_mem(const void *idl, void *mem, struct ives_err *err)
{
    const ives_TireBlock *m = idl;
    struct ives_tire_block *o = mem;
    if (check_count(m->samples._length, IVES_BLOCK_MAX, "samples", err) < 0)
        return -1;
    o->t_ns = m->t_ns;
    o->dt_s = m->dt_s;
    o->mu_x = m->mu_x;
    o->dmu_domega = m->dmu_domega;
    o->dmu_dv = m->dmu_dv;
    o->omega_ref = m->omega_ref;
    o->v_ref = m->v_ref;
    o->count = (int)m->samples._length;
    const double scalars[] = {o->dt_s, o->mu_x, o->dmu_domega, o->dmu_dv, o->omega_ref, o->v_ref};
    if (check_finite(scalars, sizeof scalars / sizeof scalars[0], "dt_s, mu_x, dmu_domega, dmu_dv, omega_ref, v_ref", err) < 0)
        return -1;
    if (!(o->dt_s > 0.0))
        return ives_err_set(err, "dt_s is %g, not positive", o->dt_s);
    for (int j = 0; j < o->count; j++) {
        const ives_TireSample *t = &m->samples._buffer[j];
        o->fz_n[j] = t->fz_n;
        o->dfz_dz[j] = t->dfz_dz;
        o->dfz_dzdot[j] = t->dfz_dzdot;
        o->z_ref_m[j] = t->z_ref_m;
        o->zdot_ref_mps[j] = t->zdot_ref_mps;
        o->zr_m[j] = t->zr_m;
        const double v[] = {t->fz_n, t->dfz_dz, t->dfz_dzdot, t->z_ref_m, t->zdot_ref_mps, t->zr_m};
        if (check_finite(v, sizeof v / sizeof v[0], "samples", err) < 0)
            return -1;
    }
    return 0;
}

static void tire_to_idl(const void *mem, void *idl, void *scratch)
{
    const struct ives_tire_block *o = mem;
    ives_TireBlock *m = idl;
    ives_TireSample *buf = scratch;
    m->t_ns = o->t_ns;
    m->dt_s = o->dt_s;
    m->mu_x = o->mu_x;
    m->dmu_domega = o->dmu_domega;
    m->dmu_dv = o->dmu_dv;
    m->omega_ref = o->omega_ref;
    m->v_ref = o->v_ref;
    for (int j = 0; j < o->count; j++)
        buf[j] = (ives_TireSample){.fz_n = o->fz_n[j], .dfz_dz = o->dfz_dz[j],
                                   .dfz_dzdot = o->dfz_dzdot[j], .z_ref_m = o->z_ref_m[j],
                                   .zdot_ref_mps = o->zdot_ref_mps[j], .zr_m = o->zr_m[j]};
    m->samples = (dds_sequence_ives_TireSample){
        ._maximum = (uint32_t)o->count, ._length = (uint32_t)o->count, ._buffer = buf, ._release = false};
}

static int64_t tire_t_ns(const void *mem) { return ((const struct ives_tire_block *)mem)->t_ns; }

/* control ---------------------------------------------------------------- */

static int control_to_mem(const void *idl, void *mem, struct ives_err *err)
{
    const ives_Control *m = idl;
    struct ives_control *o = mem;
    o->t_ns = m->t_ns;
    o->u_n = m->u_n;
    o->u_raw_n = m->u_raw_n;
    o->tau_sched_ms = m->tau_sched_ms;
    CHECK1(o->u_n, "u_n");
    CHECK1(o->u_raw_n, "u_raw_n");
    CHECK1(o->tau_sched_ms, "tau_sched_ms");
    return 0;
}

static void control_to_idl(const void *mem, void *idl, void *scratch)
{
    (void)scratch;
    const struct ives_control *o = mem;
    ives_Control *m = idl;
    m->t_ns = o->t_ns;
    m->u_n = o->u_n;
    m->u_raw_n = o->u_raw_n;
    m->tau_sched_ms = o->tau_sched_ms;
}

static int64_t control_t_ns(const void *mem) { return ((const struct ives_control *)mem)->t_ns; }

/* The five batches are laid out as struct lab_copy_idl. */
#define COPY_LAYOUT(B) \
    _Static_assert(sizeof(B) == sizeof(struct lab_copy_idl) && \
                       offsetof(B, run_id) == offsetof(struct lab_copy_idl, run_id) && \
                       sizeof(((B *)0)->run_id) == sizeof(((struct lab_copy_idl *)0)->run_id) && \
                       offsetof(B, wall_ns) == offsetof(struct lab_copy_idl, wall_ns) && \
                       offsetof(B, samples) == offsetof(struct lab_copy_idl, samples) && \
                       offsetof(B, samples._length) == offsetof(struct lab_copy_idl, samples._length) && \
                       offsetof(B, samples._buffer) == offsetof(struct lab_copy_idl, samples._buffer) && \
                       offsetof(B, samples._release) == offsetof(struct lab_copy_idl, samples._release), \
                   #B " is laid out as struct lab_copy_idl")
COPY_LAYOUT(ives_PlantStateBatch);
COPY_LAYOUT(ives_RoadWindowBatch);
COPY_LAYOUT(ives_SrmBlockBatch);
COPY_LAYOUT(ives_TireBlockBatch);
COPY_LAYOUT(ives_ControlBatch);
_Static_assert(ives_BATCH_MAX >= 1, "a batch holds a sample");

#define HEADER(T) \
    .off_run_id = offsetof(T, run_id), .off_run_index = offsetof(T, run_index), \
    .off_t_ns = offsetof(T, t_ns), .off_seq = offsetof(T, seq), .off_hash = offsetof(T, scenario_hash), \
    .off_wall_ns = offsetof(T, wall_ns), .idl_size = sizeof(T), .desc = &T##_desc, \
    .copy_desc = &T##Batch_desc
#define NO_REF .off_ref_wall_ns = SIZE_MAX, .off_ref_t_ns = SIZE_MAX
#define NO_TAU .off_tau_real_ns = SIZE_MAX, .off_act_latency_ns = SIZE_MAX

const struct ives_topic_info ives_topic_table[IVES_NTOPICS] = {
    [IVES_T_PLANT_STATE] = {.name = "ives_plant_state", .copy_name = "ives_plant_state_batch", HEADER(ives_PlantState), NO_REF,
                            .off_tau_real_ns = offsetof(ives_PlantState, tau_real_ns),
                            .off_act_latency_ns = offsetof(ives_PlantState, act_latency_ns),
                            .mem_size = sizeof(struct ives_plant_msg),
                            .scratch_size = IVES_BLOCK_MAX * sizeof(ives_PlantRecord),
                            .publisher = IVES_S_PLANT, .to_mem = plant_to_mem,
                            .to_idl = plant_to_idl, .mem_t_ns = plant_t_ns},
    [IVES_T_ROAD_WINDOW] = {.name = "ives_road_window", .copy_name = "ives_road_window_batch", HEADER(ives_RoadWindow), NO_REF, NO_TAU,
                            .mem_size = sizeof(struct ives_road_window),
                            .scratch_size = IVES_ROAD_WINDOW_MAX * sizeof(double),
                            .publisher = IVES_S_ROAD, .to_mem = road_to_mem,
                            .to_idl = road_to_idl, .mem_t_ns = road_t_ns},
    [IVES_T_SRM_BLOCK] = {.name = "ives_srm_block", .copy_name = "ives_srm_block_batch", HEADER(ives_SrmBlock), NO_REF, NO_TAU,
                          .mem_size = sizeof(struct ives_srm_block),
                          .scratch_size = IVES_BLOCK_MAX * sizeof(ives_SrmSample),
                          .publisher = IVES_S_SRM, .to_mem = srm_to_mem,
                          .to_idl = srm_to_idl, .mem_t_ns = srm_t_ns},
    [IVES_T_TIRE_BLOCK] = {.name = "ives_tire_block", .copy_name = "ives_tire_block_batch", HEADER(ives_TireBlock), NO_REF, NO_TAU,
                           .mem_size = sizeof(struct ives_tire_block),
                           .scratch_size = IVES_BLOCK_MAX * sizeof(ives_TireSample),
                           .publisher = IVES_S_TIRE, .to_mem = tire_to_mem,
                           .to_idl = tire_to_idl, .mem_t_ns = tire_t_ns},
    [IVES_T_CONTROL] = {.name = "ives_control", .copy_name = "ives_control_batch", HEADER(ives_Control), NO_TAU,
                        .off_ref_wall_ns = offsetof(ives_Control, state_wall_ns),
                        .off_ref_t_ns = offsetof(ives_Control, state_t_ns),
                        .mem_size = sizeof(struct ives_control), .scratch_size = 0,
                        .publisher = IVES_S_CONTROLLER, .to_mem = control_to_mem,
                        .to_idl = control_to_idl, .mem_t_ns = control_t_ns},
};
