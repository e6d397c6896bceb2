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
#include "ives_clock.h"
#include "ives_exchange.h"
#include "plant_model.h"
#include "srm_model.h"
#include "tire_model.h"

/* A model's output: the sample now visible and the one it will publish next. */
struct sim_slot_road { struct ives_road_window cur, next; };
struct sim_slot_srm { struct ives_srm_block cur, next; };
struct sim_slot_tire { struct ives_tire_block cur, next; };
struct sim_slot_ctrl { struct ives_control cur, next; };

struct sim_context {
    const struct ives_scenario *s;
    struct ives_exchange x;   /* the exchange constants, computed once */
    const struct road_model *road;
    struct srm_model *srm;
    struct tire_model *tire;
    struct controller_model *ctrl;
    struct plant_model *plant;
    struct sim_slot_road *road_slot;
    struct sim_slot_srm *srm_slot;
    struct sim_slot_tire *tire_slot;
    struct sim_slot_ctrl ctrl_slot;
    struct ives_run_result *res;
    struct ives_err record_err;   /* why taking a record failed */
    struct sim_run_stats *stats;
};

const char *sim_model_name(enum sim_model_id id)
{
    static const char *const names[SIM_NMODELS] = {"road", "srm", "tire", "controller", "plant"};
    return id < SIM_NMODELS ? names[id] : "?";
}

static int record_sample(void *user, const struct ives_plant_record *rec)
{
    struct sim_context *c = user;
    return ives_run_result_append(c->res, rec, 1, &c->record_err);
}

/* The boundary work of every model but the plant, at step k (time t_k). */
static int sim_boundary(struct sim_context *c, int64_t k, const struct ives_plant_state *ps,
                        struct ives_err *err)
{
    const struct ives_scenario *s = c->s;
    const int64_t h = c->x.h_ns;
    const int64_t t_k = k * h;
    double *wall = c->stats->model_wall_s;
    double t0;

    if (k % s->road_period_steps == 0) {
        t0 = ives_clock_s();
        int64_t stamp = t_k + s->road_period_steps * h;
        if (road_fill_window(c->road, ps->x_m, ps->v_mps, c->x.road_lookahead_s, stamp,
                             &c->road_slot->next, err) < 0)
            return ives_err_prefix(err, "road at t = %.6f s: ", t_k * 1e-9);
        wall[SIM_ROAD] += ives_clock_s() - t0;
    }
    if (k % s->tire_period_steps == 0) {
        t0 = ives_clock_s();
        int64_t stamp = t_k + s->tire_period_steps * h;
        if (tire_compute_block(c->tire, ps, &c->road_slot->cur, stamp, c->x.substep_s,
                               c->x.tire_block_samples, &c->tire_slot->next, err) < 0)
            return ives_err_prefix(err, "tire at t = %.6f s: ", t_k * 1e-9);
        wall[SIM_TIRE] += ives_clock_s() - t0;
    }
    if (k % s->srm_period_steps == 0) {
        t0 = ives_clock_s();
        int64_t stamp = t_k + s->srm_period_steps * h;
        if (srm_step(c->srm, ps->omega_radps, ps->v_mps, t_k, stamp, c->x.substep_s,
                     &c->srm_slot->next, err) < 0)
            return ives_err_prefix(err, "srm at t = %.6f s: ", t_k * 1e-9);
        /* The block covers the drive's [t_k, t_k + P]; the plant applies it over
         * the next period: stamp it for that period. */
        c->srm_slot->next.t_ns = stamp;
        wall[SIM_SRM] += ives_clock_s() - t0;
    }
    if (c->ctrl && k % s->controller.period_steps == 0) {
        t0 = ives_clock_s();
        int64_t stamp = t_k + s->controller.period_steps * h;
        if (controller_step(c->ctrl, ps, stamp, &c->ctrl_slot.next, err) < 0)
            return ives_err_prefix(err, "controller at t = %.6f s: ", t_k * 1e-9);
        wall[SIM_CONTROLLER] += ives_clock_s() - t0;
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

static void sim_models_free(struct sim_context *c)
{
    controller_model_free(c->ctrl);
    srm_model_free(c->srm);
    tire_model_free(c->tire);
    plant_model_free(c->plant);
    c->ctrl = NULL;
    c->srm = NULL;
    c->tire = NULL;
    c->plant = NULL;
}

/* The models of one run, made as the lab's services make them when the run
 * begins: the plant, the tyre, the drive, and in an ass_dvas run the
 * controller, counting the delay tau_s itself. On failure none is left. */
static int sim_models_create(struct sim_context *c, const struct ives_run_spec *spec,
                             const struct controller_gains *gains, double tau_s, struct ives_err *err)
{
    const struct ives_scenario *s = c->s;
    const double v0 = s->run.speed_mps;
    const double load = ives_static_load(s, spec->structure);
    if (plant_model_create(&c->plant, spec->structure, &s->plant, &s->wheel, spec->uemf, s->srm.air_gap_m,
                           load, v0, 0, err) < 0 ||
        tire_model_create(&c->tire, &s->tire, s->plant.k_t, s->wheel.r_t, load, v0 / s->wheel.r_t, err) < 0 ||
        srm_model_create(&c->srm, &s->srm, v0, 0, err) < 0 ||
        (spec->structure == PLANT_ASS_DVAS &&
         controller_model_create(&c->ctrl, gains, tau_s, s->controller.period_steps * c->x.h_ns * 1e-9,
                                 s->controller.u_max_n, err) < 0)) {
        sim_models_free(c);
        return -1;
    }
    plant_model_limit_control(c->plant, s->controller.u_max_n);
    return 0;
}

int sim_run(const struct ives_scenario *s, const struct road_model *road,
            const struct ives_run_spec *spec, const struct controller_gains *gains, const char *dir,
            struct ives_run_result *res, struct sim_run_stats *stats, struct ives_err *err)
{
    int rc = -1;
    double wall0 = ives_clock_s();
    struct sim_run_stats own_stats;
    if (!stats)
        stats = &own_stats;
    memset(stats, 0, sizeof *stats);
    if (spec->structure == PLANT_ASS_DVAS && !gains)
        return ives_err_set(err, "sim: case %d is ass_dvas but has no gains", spec->case_no);
    if (ives_run_result_begin(res, s, spec, spec->structure == PLANT_ASS_DVAS ? gains->name : NULL, dir,
                              err) < 0) {
        ives_run_result_free(res);
        return -1;
    }

    struct sim_context c = {.s = s, .road = road, .res = res, .stats = stats};
    ives_exchange_init(&c.x, s);
    const int64_t h = c.x.h_ns;

    c.road_slot = calloc(1, sizeof *c.road_slot);
    c.srm_slot = calloc(1, sizeof *c.srm_slot);
    c.tire_slot = calloc(1, sizeof *c.tire_slot);
    if (!c.road_slot || !c.srm_slot || !c.tire_slot) {
        ives_err_set(err, "sim: out of memory");
        goto out_free_slots;
    }
    if (sim_models_create(&c, spec, gains, spec->tau_ms * 1e-3, err) < 0)
        goto out_free_slots;

    /* Initial samples, stamped 0: road and tyre from the initial plant state,
     * the drive not yet energised, no control force. */
    {
        struct ives_plant_state ps;
        plant_output(c.plant, &ps);
        if (road_fill_window(road, ps.x_m, ps.v_mps, c.x.road_lookahead_s, 0, &c.road_slot->cur, err) < 0)
            goto out_free_ctrl;
        if (tire_compute_block(c.tire, &ps, &c.road_slot->cur, 0, c.x.substep_s, c.x.tire_block_samples,
                               &c.tire_slot->cur, err) < 0)
            goto out_free_ctrl;
        struct ives_srm_block *b = &c.srm_slot->cur;
        b->t_ns = 0;
        b->dt_s = c.x.substep_s;
        b->count = c.x.srm_block_samples;
        c.ctrl_slot.cur.t_ns = 0;
        c.road_slot->next.t_ns = -1;
        c.tire_slot->next.t_ns = -1;
        c.srm_slot->next.t_ns = -1;
        c.ctrl_slot.next.t_ns = -1;
    }

    for (int64_t k = 0; k < c.x.n_steps; k++) {
        const int64_t t_k = k * h;
        sim_promote(&c, t_k);
        struct ives_plant_state ps;
        plant_output(c.plant, &ps);
        if (sim_boundary(&c, k, &ps, err) < 0)
            goto out_free_ctrl;
        double t0 = ives_clock_s();
        if (plant_step(c.plant, &c.srm_slot->cur, &c.tire_slot->cur, c.ctrl ? &c.ctrl_slot.cur : NULL,
                       t_k + h, c.x.substep_s, record_sample, &c, err) < 0) {
            if (c.record_err.msg[0])
                *err = c.record_err;
            goto out_free_ctrl;
        }
        stats->model_wall_s[SIM_PLANT] += ives_clock_s() - t0;
    }
    long rhs, jac;
    plant_stats(c.plant, &stats->cvode_steps, &rhs, &jac);
    struct ives_actuation act;
    plant_actuation(c.plant, &act);
    ives_run_result_actuation(res, &act);
    if (ives_run_result_end(res, err) < 0)
        goto out_free_ctrl;
    rc = 0;

out_free_ctrl:
    sim_models_free(&c);
out_free_slots:
    free(c.tire_slot);
    free(c.srm_slot);
    free(c.road_slot);
    stats->wall_s = ives_clock_s() - wall0;
    if (rc < 0)
        ives_run_result_free(res);
    return rc;
}

int sim_road_create(const struct ives_scenario *s, struct road_model **road, struct ives_err *err)
{
    struct ives_exchange x;
    ives_exchange_init(&x, s);
    return road_model_create(road, &s->road, s->run.speed_mps, x.road_x_min_m, x.road_x_max_m, err);
}

int sim_check(const struct ives_scenario *s, const struct ives_run_spec *specs, int n_runs,
              const struct controller_gains *gains, struct ives_err *err)
{
    struct road_model *road = NULL;
    if (sim_road_create(s, &road, err) < 0)
        return -1;
    road_model_free(road);
    for (int i = 0; i < n_runs; i++) {
        const struct ives_run_spec *f = &specs[i];
        struct sim_context c = {.s = s};
        ives_exchange_init(&c.x, s);
        /* in real time the controller counts no delay: the lab injects the
         * run's on the control link (ives-controller's run_begin) */
        double tau_s = s->run.mode == IVES_MODE_REALTIME ? 0.0 : f->tau_ms * 1e-3;
        if (sim_models_create(&c, f, f->structure == PLANT_ASS_DVAS ? &gains[f->case_no - 1] : NULL, tau_s,
                              err) < 0)
            return ives_err_prefix(err, "run of case %d (tau %g ms, UEMF %s): ", f->case_no, f->tau_ms,
                                   f->uemf ? "on" : "off");
        sim_models_free(&c);
    }
    return 0;
}

struct sim_pool {
    const struct ives_scenario *s;
    const struct sim_job *jobs;
    const char *dir;
    struct ives_run_result *results;
    struct sim_run_stats *stats;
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
        const struct sim_job *j = &p->jobs[i];
        struct ives_err err;
        if (sim_run(p->s, j->road, j->spec, j->gains, p->dir, &p->results[i], p->stats ? &p->stats[i] : NULL,
                    &err) < 0) {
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

int sim_run_jobs(const struct ives_scenario *s, const struct sim_job *jobs, const char *dir,
                 struct ives_run_result *results, struct sim_run_stats *stats, int n_runs, int threads,
                 struct ives_err *err)
{
    struct sim_pool p = {.s = s, .jobs = jobs, .dir = dir, .results = results, .stats = stats,
                         .n_runs = n_runs, .next = 0, .failed_run = -1};
    if (pthread_mutex_init(&p.lock, NULL) != 0)
        return ives_err_set(err, "sim: pthread_mutex_init failed");
    if (threads > n_runs)
        threads = n_runs;
    if (threads > SIM_MAX_JOBS)
        threads = SIM_MAX_JOBS;
    pthread_t th[SIM_MAX_JOBS];
    int started = 0;
    for (int i = 1; i < threads; i++) {
        if (pthread_create(&th[started], NULL, sim_pool_worker, &p) != 0)
            break; /* fewer threads: still correct, only slower */
        started++;
    }
    sim_pool_worker(&p);
    for (int i = 0; i < started; i++)
        pthread_join(th[i], NULL);
    pthread_mutex_destroy(&p.lock);
    if (p.failed_run >= 0) {
        const struct ives_run_spec *f = jobs[p.failed_run].spec;
        for (int i = 0; i < n_runs; i++)
            ives_run_result_free(&results[i]);
        return ives_err_set(err, "run of case %d (tau %g ms, UEMF %s) failed: %s", f->case_no,
                            f->tau_ms, f->uemf ? "on" : "off", p.err.msg);
    }
    return 0;
}

int sim_run_all(const struct ives_scenario *s, const struct road_model *road,
                const struct ives_run_spec *specs, const struct controller_gains *gains, const char *dir,
                struct ives_run_result *results, struct sim_run_stats *stats, int n_runs, int jobs,
                struct ives_err *err)
{
    struct sim_job *list = calloc(n_runs > 0 ? (size_t)n_runs : 1, sizeof *list);
    if (!list)
        return ives_err_set(err, "sim: out of memory");
    for (int i = 0; i < n_runs; i++) {
        list[i].road = road;
        list[i].spec = &specs[i];
        list[i].gains = specs[i].structure == PLANT_ASS_DVAS ? &gains[specs[i].case_no - 1] : NULL;
    }
    int rc = sim_run_jobs(s, list, dir, results, stats, n_runs, jobs, err);
    free(list);
    return rc;
}
