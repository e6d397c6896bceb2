/*
 * sim_runner: one coupled run in one process: the lab's five periodic
 * components (services/<x>/<x>_service.c) on the in-process transport
 * (common/lab/ives_inproc.c), which steps them in one thread under the
 * exchange rule of docs/architecture.md. Every model M with period P_M (a
 * whole number of base steps h), at each of its boundaries t_n, reads the
 * latest sample of each input stamped <= t_n, and publishes its next sample
 * stamped t_n + P_M; the plant runs at the base step. The exchange is the
 * lab's own code, so ives-sim and the lab agree by construction; the
 * recorder's part (each plant state's records into the run's result) is
 * the sink below.
 */
#include "sim_runner.h"

#include <stdlib.h>
#include <string.h>
#include <pthread.h>

#include "controller_service.h"
#include "ives_clock.h"
#include "ives_exchange.h"
#include "ives_inproc.h"
#include "plant_service.h"
#include "road_service.h"
#include "srm_service.h"
#include "tire_service.h"

const char *sim_model_name(enum sim_model_id id)
{
    static const char *const names[SIM_NMODELS] = {"road", "srm", "tire", "controller", "plant"};
    return id < SIM_NMODELS ? names[id] : "?";
}

/* The recorder's part: the records and the actuation counts of every plant
 * state, as recorder_take.c takes them over DDS. */
static ives_return_t sim_take_plant_state(void *user, const struct ives_plant_msg *m, struct ives_err *err)
{
    struct ives_run_result *res = user;
    if (ives_run_result_append(res, m->rec, (size_t)m->n_rec, err) < 0)
        return IVES_RC_ERROR;
    ives_run_result_actuation(res, &m->st.act);
    return IVES_RC_OK;
}

/* The periodic components of the lab, in the service table's order. */
static const struct ives_component *const sim_components[] = {&ives_road_component, &ives_srm_component,
                                                              &ives_tire_component, &ives_controller_component,
                                                              &ives_plant_component};

int sim_run(const struct ives_scenario *s, const struct road_model *road,
            const struct ives_run_spec *spec, const struct controller_gains *gains, const char *dir,
            struct ives_run_result *res, struct sim_run_stats *stats, struct ives_err *err)
{
    double wall0 = ives_clock_s();
    if (stats)
        memset(stats, 0, sizeof *stats);
    if (spec->structure == PLANT_ASS_DVAS && !gains)
        return ives_err_set(err, "sim: case %d is ass_dvas but has no gains", spec->case_no);
    if (ives_run_result_begin(res, s, spec, spec->structure == PLANT_ASS_DVAS ? gains->name : NULL, dir,
                              err) < 0) {
        ives_run_result_free(res);
        return -1;
    }
    const struct ives_component_given given = {.road = road, .gains = gains};
    const struct ives_inproc_sink sink = {.user = res, .plant_state = sim_take_plant_state};
    struct ives_inproc_stats st = {{0}, {0}};
    int rc = ives_inproc_run(sim_components, IVES_NSERVICES - 1, s, spec, &given, &sink, stderr, stats ? &st : NULL, err) ==
                     IVES_RC_OK && ives_run_result_end(res, err) == 0
                 ? 0
                 : -1;
    if (stats) {
        for (int k = 0; k < SIM_NMODELS; k++)
            stats->model_wall_s[k] = st.step_wall_s[k];
        stats->cvode_steps = st.internal_steps[IVES_S_PLANT];
        stats->wall_s = ives_clock_s() - wall0;
    }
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
    int rc = 0;
    for (int i = 0; rc == 0 && i < n_runs; i++) {
        const struct ives_run_spec *f = &specs[i];
        const struct ives_component_given given = {
            .road = road, .gains = f->structure == PLANT_ASS_DVAS ? &gains[f->case_no - 1] : NULL};
        if (ives_inproc_check(sim_components, IVES_NSERVICES - 1, s, f, &given, stderr, err) != IVES_RC_OK)
            rc = ives_err_prefix(err, "run of case %d (tau %g ms, UEMF %s): ", f->case_no, f->tau_ms,
                                 f->uemf ? "on" : "off");
    }
    road_model_free(road);
    return rc;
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
