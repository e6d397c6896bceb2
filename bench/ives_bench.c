/*
 * ives-bench: wall time of the Table 2 + Table 3 regeneration and the cost of
 * each model per simulated second, measured on the runs a scenario asks for.
 * A benchmark, not a test: it prints numbers and checks nothing.
 * Usage: ives-bench SCENARIO.ini [--set section.key=value ...] [--repeat N]
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ives_scenario.h"
#include "road_model.h"
#include "sim_runner.h"

struct bench_pool {
    const struct ives_scenario *s;
    const struct road_model *road;
    const struct ives_run_spec *specs;
    struct sim_run_result *res;
    int n, next, failed;
    struct ives_err err;
    pthread_mutex_t lock;
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void *bench_worker(void *arg)
{
    struct bench_pool *p = arg;
    for (;;) {
        pthread_mutex_lock(&p->lock);
        int i = p->failed ? -1 : (p->next < p->n ? p->next++ : -1);
        pthread_mutex_unlock(&p->lock);
        if (i < 0)
            return NULL;
        struct ives_err err;
        if (sim_run(p->s, p->road, &p->specs[i], &p->res[i], &err) < 0) {
            pthread_mutex_lock(&p->lock);
            p->failed = 1;
            p->err = err;
            pthread_mutex_unlock(&p->lock);
        }
    }
}

/* Runs every spec on `threads` threads; returns the wall time, or -1. */
static double bench_all(struct bench_pool *p, int threads)
{
    p->next = 0;
    p->failed = 0;
    double t0 = now_s();
    pthread_t th[8];
    int started = 0;
    for (int i = 1; i < threads && i < 8; i++)
        if (pthread_create(&th[started], NULL, bench_worker, p) == 0)
            started++;
    bench_worker(p);
    for (int i = 0; i < started; i++)
        pthread_join(th[i], NULL);
    return p->failed ? -1.0 : now_s() - t0;
}

int main(int argc, char **argv)
{
    const char *path = NULL;
    const char *sets[128];
    int n_sets = 0, repeat = 3;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--set") == 0 && i + 1 < argc && n_sets < 128) {
            sets[n_sets++] = argv[++i];
        } else if (strcmp(argv[i], "--repeat") == 0 && i + 1 < argc) {
            repeat = atoi(argv[++i]);
            if (repeat < 1 || repeat > 100) {
                fprintf(stderr, "ives-bench: --repeat takes 1..100\n");
                return 2;
            }
        } else if (argv[i][0] != '-' && !path) {
            path = argv[i];
        } else {
            fprintf(stderr, "usage: ives-bench SCENARIO.ini [--set section.key=value ...] [--repeat N]\n");
            return 2;
        }
    }
    if (!path) {
        fprintf(stderr, "usage: ives-bench SCENARIO.ini [--set section.key=value ...] [--repeat N]\n");
        return 2;
    }
    struct ives_err err;
    struct ives_scenario s;
    if (ives_scenario_load(&s, path, sets, n_sets, &err) < 0) {
        fprintf(stderr, "ives-bench: %s\n", err.msg);
        return 1;
    }
    struct ives_run_spec specs[IVES_MAX_RUNS];
    int n = ives_scenario_runs(&s, specs, IVES_MAX_RUNS, &err);
    double x0, x1;
    sim_road_range(&s, &x0, &x1);
    struct road_model *road = NULL;
    double tr0 = now_s();
    if (n < 0 || road_model_create(&road, &s.road, s.run.speed_mps, x0, x1, &err) < 0) {
        fprintf(stderr, "ives-bench: %s\n", err.msg);
        ives_scenario_free(&s);
        return 1;
    }
    double road_build = now_s() - tr0;
    struct sim_run_result *res = calloc((size_t)n, sizeof *res);
    struct bench_pool p = {.s = &s, .road = road, .specs = specs, .res = res, .n = n};
    pthread_mutex_init(&p.lock, NULL);

    printf("scenario %s: %d runs of %.2f s simulated, exchange %d us, substep %d us\n", s.run.name, n,
           s.run.duration_s, s.run.exchange_us, s.run.substep_us);
    printf("road profile build: %.1f ms (once, shared by the runs)\n", road_build * 1e3);
    int rc = 0;
    for (int threads = 1; threads <= 2 && rc == 0; threads++) {
        double best = 1e30;
        for (int r = 0; r < repeat; r++) {
            for (int i = 0; i < n; i++)
                sim_run_result_free(&res[i]);
            double w = bench_all(&p, threads);
            if (w < 0) {
                fprintf(stderr, "ives-bench: %s\n", p.err.msg);
                rc = 1;
                break;
            }
            if (w < best)
                best = w;
        }
        if (rc == 0)
            printf("all %d runs on %d thread%s: best of %d = %.3f s wall\n", n, threads,
                   threads > 1 ? "s" : "", repeat, best);
    }
    if (rc == 0) {
        double model[SIM_NMODELS] = {0}, sim_s = 0.0, wall = 0.0;
        long steps = 0;
        for (int i = 0; i < n; i++) {
            for (int k = 0; k < SIM_NMODELS; k++)
                model[k] += res[i].model_wall_s[k];
            sim_s += s.run.duration_s;
            wall += res[i].wall_s;
            steps += res[i].cvode_steps;
        }
        printf("cost per simulated second (last repetition, 2 threads, summed over runs):\n");
        for (int k = 0; k < SIM_NMODELS; k++)
            printf("  %-10s %8.2f ms\n", sim_model_name((enum sim_model_id)k), 1e3 * model[k] / sim_s);
        printf("  %-10s %8.2f ms (whole run, incl. setup and recording)\n", "total", 1e3 * wall / sim_s);
        printf("CVODE steps per simulated second: %.0f\n", (double)steps / sim_s);
    }
    for (int i = 0; i < n; i++)
        sim_run_result_free(&res[i]);
    free(res);
    pthread_mutex_destroy(&p.lock);
    road_model_free(road);
    ives_scenario_free(&s);
    return rc;
}
