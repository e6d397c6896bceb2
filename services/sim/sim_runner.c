/*
 * sim_runner: the multi-rate Jacobi exchange of docs/architecture.md, in one
 * process. Every model M with period P_M (a whole number of base steps h):
 *   at each of its boundaries t_n, reads the latest sample of each input
 *   stamped <= t_n, and publishes its next sample stamped t_n + P_M.
 * The plant runs at the base step. Nothing read at t_n was computed from
 * data stamped t_n, so there is no algebraic loop and the order in which the
 * models are stepped within a boundary does not matter.
 */
#include "sim_runner.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <pthread.h>

#include "controller_model.h"
#include "ives_array.h"
#include "ives_clock.h"
#include "srm_model.h"
#include "tire_model.h"

/* A model's output: the sample now visible and the one it will publish next. */
struct sim_slot_road { struct ives_road_window cur, next; };
struct sim_slot_srm { struct ives_srm_block cur, next; };
struct sim_slot_tire { struct ives_tire_block cur, next; };
struct sim_slot_ctrl { struct ives_control cur, next; };

struct sim_context {
    const struct ives_scenario *s;
    const struct road_model *road;
    struct srm_model *srm;
    struct tire_model *tire;
    struct controller_model *ctrl;
    struct plant_model *plant;
    struct sim_slot_road *road_slot;
    struct sim_slot_srm *srm_slot;
    struct sim_slot_tire *tire_slot;
    struct sim_slot_ctrl ctrl_slot;
    struct sim_run_result *res;
};

const char *sim_model_name(enum sim_model_id id)
{
    static const char *const names[SIM_NMODELS] = {"road", "srm", "tire", "controller", "plant"};
    return id < SIM_NMODELS ? names[id] : "?";
}

double sim_road_lookahead_s(const struct ives_scenario *s)
{
    /* The tyre at t_k predicts up to t_k + 2 P_tire from a window computed at
     * most 2 P_road - h earlier (docs/architecture.md). */
    double h = s->run.exchange_us * 1e-6;
    return 2.0 * h * (double)(s->road_period_steps + s->tire_period_steps);
}

void sim_road_range(const struct ives_scenario *s, double *x_min, double *x_max)
{
    double v = s->run.speed_mps;
    *x_min = -(s->road.window_back_m + 1.0);
    *x_max = 1.25 * v * s->run.duration_s + 1.5 * v * sim_road_lookahead_s(s) +
             s->road.window_ahead_m + 1.0;
}

int sim_run_result_append(struct sim_run_result *res, const struct plant_record *rec, size_t n)
{
    if (n == 0)
        return 0;
    struct plant_record *p = ives_array_reserve(res->rec, &res->cap_rec, res->n_rec + n, sizeof *p, 4096);
    if (!p)
        return -1;
    res->rec = p;
    memcpy(res->rec + res->n_rec, rec, n * sizeof *rec);
    res->n_rec += n;
    return 0;
}

static int record_sample(void *user, const struct plant_record *rec)
{
    return sim_run_result_append(user, rec, 1);
}

void sim_rms_window(const struct ives_scenario *s, const struct sim_run_result *res, size_t *i0, size_t *i1)
{
    /* half a sample of slack so both window ends are included exactly */
    double slack = 0.5 * s->run.substep_us * 1e-6;
    size_t a = 0;
    while (a < res->n_rec && res->rec[a].t_s < s->run.rms_start_s - slack)
        a++;
    size_t b = a;
    while (b < res->n_rec && res->rec[b].t_s <= s->run.rms_end_s + slack)
        b++;
    *i0 = a;
    *i1 = b;
}

int sim_compute_rms(const struct ives_scenario *s, struct sim_run_result *res, struct ives_err *err)
{
    double sum[4] = {0, 0, 0, 0}, umax = 0.0;
    size_t i0, i1;
    sim_rms_window(s, res, &i0, &i1);
    size_t n = i1 - i0;
    for (size_t i = i0; i < i1; i++) {
        const struct plant_record *r = &res->rec[i];
        sum[0] += r->sma * r->sma;
        sum[1] += r->ecc * r->ecc;
        sum[2] += r->rs * r->rs;
        sum[3] += r->td * r->td;
        umax = fmax(umax, fabs(r->u_n));
    }
    if (n == 0)
        return ives_err_set(err, "sim: no sample in the RMS window [%g, %g] s", s->run.rms_start_s,
                            s->run.rms_end_s);
    double dn = (double)n;
    res->rms.sma = sqrt(sum[0] / dn);
    res->rms.ecc = sqrt(sum[1] / dn);
    res->rms.rs = sqrt(sum[2] / dn);
    res->rms.td = sqrt(sum[3] / dn);
    res->u_max_abs = umax;
    return 0;
}

/* The boundary work of every model but the plant, at step k (time t_k). */
static int sim_boundary(struct sim_context *c, int64_t k, const struct ives_plant_state *ps,
                        struct ives_err *err)
{
    const struct ives_scenario *s = c->s;
    const int64_t h = ives_exchange_ns(s);
    const int64_t t_k = k * h;
    const double sub_s = s->run.substep_us * 1e-6;
    double t0;

    if (k % s->road_period_steps == 0) {
        t0 = ives_clock_s();
        int64_t stamp = t_k + s->road_period_steps * h;
        if (road_fill_window(c->road, ps->x_m, ps->v_mps, sim_road_lookahead_s(s), stamp,
                             &c->road_slot->next, err) < 0)
            return ives_err_prefix(err, "road at t = %.6f s: ", t_k * 1e-9);
        c->res->model_wall_s[SIM_ROAD] += ives_clock_s() - t0;
    }
    if (k % s->tire_period_steps == 0) {
        t0 = ives_clock_s();
        int64_t stamp = t_k + s->tire_period_steps * h;
        if (tire_compute_block(c->tire, ps, &c->road_slot->cur, stamp, sub_s, ives_block_samples(s->tire_period_steps, s->run.exchange_us, s->run.substep_us),
                               &c->tire_slot->next, err) < 0)
            return ives_err_prefix(err, "tire at t = %.6f s: ", t_k * 1e-9);
        c->res->model_wall_s[SIM_TIRE] += ives_clock_s() - t0;
    }
    if (k % s->srm_period_steps == 0) {
        t0 = ives_clock_s();
        int64_t stamp = t_k + s->srm_period_steps * h;
        if (srm_step(c->srm, ps->omega_radps, ps->v_mps, t_k, stamp, sub_s, &c->srm_slot->next, err) < 0)
            return ives_err_prefix(err, "srm at t = %.6f s: ", t_k * 1e-9);
        /* The block covers the drive's [t_k, t_k + P]; the plant applies it over
         * the next period: stamp it for that period. */
        c->srm_slot->next.t_ns = stamp;
        c->res->model_wall_s[SIM_SRM] += ives_clock_s() - t0;
    }
    if (c->ctrl && k % s->controller.period_steps == 0) {
        t0 = ives_clock_s();
        int64_t stamp = t_k + s->controller.period_steps * h;
        if (controller_step(c->ctrl, ps, stamp, &c->ctrl_slot.next, err) < 0)
            return ives_err_prefix(err, "controller at t = %.6f s: ", t_k * 1e-9);
        c->res->model_wall_s[SIM_CONTROLLER] += ives_clock_s() - t0;
    }
    return 0;
}

/* Makes every sample stamped <= t_k visible. */
static void sim_promote(struct sim_context *c, int64_t t_k)
{
    if (c->road_slot->next.t_ns == t_k)
        c->road_slot->cur = c->road_slot->next;
    if (c->tire_slot->next.t_ns == t_k)
        c->tire_slot->cur = c->tire_slot->next;
    if (c->srm_slot->next.t_ns == t_k)
        c->srm_slot->cur = c->srm_slot->next;
    if (c->ctrl && c->ctrl_slot.next.t_ns == t_k)
        c->ctrl_slot.cur = c->ctrl_slot.next;
}

int sim_run(const struct ives_scenario *s, const struct road_model *road,
            const struct ives_run_spec *spec, const struct controller_gains *gains,
            struct sim_run_result *res, struct ives_err *err)
{
    int rc = -1;
    double wall0 = ives_clock_s();
    memset(res, 0, sizeof *res);
    res->spec = *spec;
    snprintf(res->controller, sizeof res->controller, "none");

    struct sim_context c = {.s = s, .road = road, .res = res};
    const int64_t h = ives_exchange_ns(s);
    const int64_t n_steps = (int64_t)llround(s->run.duration_s * 1e9) / h;
    const double sub_s = s->run.substep_us * 1e-6;
    const double v0 = s->run.speed_mps;
    const double omega0 = v0 / s->wheel.r_t;
    const double load = ives_static_load(s, spec->structure);

    c.road_slot = calloc(1, sizeof *c.road_slot);
    c.srm_slot = calloc(1, sizeof *c.srm_slot);
    c.tire_slot = calloc(1, sizeof *c.tire_slot);
    if (!c.road_slot || !c.srm_slot || !c.tire_slot) {
        ives_err_set(err, "sim: out of memory");
        goto out_free_slots;
    }
    if (plant_model_create(&c.plant, spec->structure, &s->plant, &s->wheel, spec->uemf,
                           s->srm.air_gap_m, load, v0, 0, err) < 0)
        goto out_free_slots;
    if (tire_model_create(&c.tire, &s->tire, s->plant.k_t, s->wheel.r_t, load, omega0, err) < 0)
        goto out_free_plant;
    if (srm_model_create(&c.srm, &s->srm, v0, 0, err) < 0)
        goto out_free_tire;
    if (spec->structure == PLANT_ASS_DVAS) {
        if (!gains) {
            ives_err_set(err, "sim: case %d is ass_dvas but has no gains", spec->case_no);
            goto out_free_srm;
        }
        double period_s = s->controller.period_steps * h * 1e-9;
        if (controller_model_create(&c.ctrl, gains, spec->tau_ms * 1e-3, period_s,
                                    s->controller.u_max_n, err) < 0)
            goto out_free_srm;
        snprintf(res->controller, sizeof res->controller, "%s", gains->name);
    }

    /* Initial samples, stamped 0: road and tyre from the initial plant state,
     * the drive not yet energised, no control force. */
    {
        struct ives_plant_state ps;
        plant_output(c.plant, &ps);
        if (road_fill_window(road, ps.x_m, ps.v_mps, sim_road_lookahead_s(s), 0, &c.road_slot->cur, err) < 0)
            goto out_free_ctrl;
        if (tire_compute_block(c.tire, &ps, &c.road_slot->cur, 0, sub_s, ives_block_samples(s->tire_period_steps, s->run.exchange_us, s->run.substep_us),
                               &c.tire_slot->cur, err) < 0)
            goto out_free_ctrl;
        struct ives_srm_block *b = &c.srm_slot->cur;
        b->t_ns = 0;
        b->dt_s = sub_s;
        b->count = ives_block_samples(s->srm_period_steps, s->run.exchange_us, s->run.substep_us);
        c.ctrl_slot.cur.t_ns = 0;
        c.road_slot->next.t_ns = -1;
        c.tire_slot->next.t_ns = -1;
        c.srm_slot->next.t_ns = -1;
        c.ctrl_slot.next.t_ns = -1;
    }

    for (int64_t k = 0; k < n_steps; k++) {
        const int64_t t_k = k * h;
        sim_promote(&c, t_k);
        struct ives_plant_state ps;
        plant_output(c.plant, &ps);
        if (sim_boundary(&c, k, &ps, err) < 0)
            goto out_free_ctrl;
        double t0 = ives_clock_s();
        if (plant_step(c.plant, &c.srm_slot->cur, &c.tire_slot->cur, c.ctrl ? &c.ctrl_slot.cur : NULL,
                       t_k + h, sub_s, record_sample, res, err) < 0)
            goto out_free_ctrl;
        res->model_wall_s[SIM_PLANT] += ives_clock_s() - t0;
    }
    plant_stats(c.plant, &res->cvode_steps, &res->cvode_rhs, &res->cvode_jac);
    res->srm_peak_current_a = srm_peak_current(c.srm);
    if (sim_compute_rms(s, res, err) < 0)
        goto out_free_ctrl;
    rc = 0;

out_free_ctrl:
    controller_model_free(c.ctrl);
out_free_srm:
    srm_model_free(c.srm);
out_free_tire:
    tire_model_free(c.tire);
out_free_plant:
    plant_model_free(c.plant);
out_free_slots:
    free(c.tire_slot);
    free(c.srm_slot);
    free(c.road_slot);
    res->wall_s = ives_clock_s() - wall0;
    if (rc < 0)
        sim_run_result_free(res);
    return rc;
}

void sim_run_result_free(struct sim_run_result *res)
{
    free(res->rec);
    res->rec = NULL;
    res->n_rec = 0;
    res->cap_rec = 0;
}

struct sim_pool {
    const struct ives_scenario *s;
    const struct road_model *road;
    const struct ives_run_spec *specs;
    const struct controller_gains *gains;
    struct sim_run_result *results;
    int n_runs;
    int next;        /* next run to take */
    int failed_run;  /* first failed run, -1 if none */
    struct ives_err err;
    pthread_mutex_t lock;
};

static void *sim_pool_worker(void *arg)
{
    struct sim_pool *p = arg;
    for (;;) {
        pthread_mutex_lock(&p->lock);
        int i = p->failed_run < 0 && p->next < p->n_runs ? p->next++ : -1;
        pthread_mutex_unlock(&p->lock);
        if (i < 0)
            return NULL;
        const struct ives_run_spec *spec = &p->specs[i];
        const struct controller_gains *g =
            spec->structure == PLANT_ASS_DVAS ? &p->gains[spec->case_no - 1] : NULL;
        struct ives_err err;
        if (sim_run(p->s, p->road, spec, g, &p->results[i], &err) < 0) {
            pthread_mutex_lock(&p->lock);
            if (p->failed_run < 0) {
                p->failed_run = i;
                p->err = err;
            }
            pthread_mutex_unlock(&p->lock);
            return NULL;
        }
    }
}

int sim_run_all(const struct ives_scenario *s, const struct road_model *road,
                const struct ives_run_spec *specs, const struct controller_gains *gains,
                struct sim_run_result *results, int n_runs, int jobs, struct ives_err *err)
{
    struct sim_pool p = {.s = s, .road = road, .specs = specs, .gains = gains, .results = results,
                         .n_runs = n_runs, .next = 0, .failed_run = -1};
    if (pthread_mutex_init(&p.lock, NULL) != 0)
        return ives_err_set(err, "sim: pthread_mutex_init failed");
    if (jobs > n_runs)
        jobs = n_runs;
    if (jobs > SIM_MAX_JOBS)
        jobs = SIM_MAX_JOBS;
    pthread_t threads[SIM_MAX_JOBS];
    int started = 0;
    for (int i = 1; i < jobs; i++) {
        if (pthread_create(&threads[started], NULL, sim_pool_worker, &p) != 0)
            break; /* fewer threads: still correct, only slower */
        started++;
    }
    sim_pool_worker(&p);
    for (int i = 0; i < started; i++)
        pthread_join(threads[i], NULL);
    pthread_mutex_destroy(&p.lock);
    if (p.failed_run >= 0) {
        const struct ives_run_spec *f = &specs[p.failed_run];
        for (int i = 0; i < n_runs; i++)
            sim_run_result_free(&results[i]);
        return ives_err_set(err, "run of case %d (tau %g ms, UEMF %s) failed: %s", f->case_no,
                            f->tau_ms, f->uemf ? "on" : "off", p.err.msg);
    }
    return 0;
}

int sim_load_gains(const struct ives_scenario *s, struct controller_gains gains[IVES_NCASES],
                   struct ives_err *err)
{
    memset(gains, 0, sizeof(struct controller_gains) * IVES_NCASES);
    char hash[IVES_PLANT_HASH_LEN];
    ives_plant_hash(s, hash);
    for (int c = 0; c < IVES_NCASES; c++) {
        if (!s->cases[c].gains[0])
            continue;
        if (controller_gains_load(s->cases[c].gains, &gains[c], err) < 0)
            return ives_err_prefix(err, "case%d.gains: ", c + 1);
        /* Gains designed by ives-synth carry the hash of their design model;
         * the published presets carry none (they come from the paper's model). */
        if (gains[c].plant_hash[0] && strcmp(gains[c].plant_hash, hash) != 0)
            return ives_err_set(err, "case%d.gains: %s was designed for the plant %s, but this "
                                "scenario's plant is %s (the keys of ives_plant_hash differ: plant.*, "
                                "controller.u_max_n, z1_max_m, z2_max_m, tire.*, wheel.r_t, "
                                "run.speed_mps); run ives-synth on this scenario",
                                c + 1, s->cases[c].gains, gains[c].plant_hash, hash);
    }
    return 0;
}
