/*
 * ives-bench: wall time of the Table 2 + Table 3 regeneration and the cost of
 * each model per simulated second, measured on the runs a scenario asks for.
 * A benchmark, not a test: it prints numbers and checks nothing.
 * Usage: ives-bench SCENARIO.ini [--set section.key=value ...] [--repeat N]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ives_clock.h"
#include "ives_scenario.h"
#include "road_model.h"
#include "sim_runner.h"

#define BENCH_MAX_SETS 128

static void bench_usage(void)
{
    fprintf(stderr, "usage: ives-bench SCENARIO.ini [--set section.key=value ...] [--repeat N]\n");
}

int main(int argc, char **argv)
{
    const char *path = NULL;
    const char *sets[BENCH_MAX_SETS];
    int n_sets = 0, repeat = 3;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--set") == 0 && i + 1 < argc && n_sets < BENCH_MAX_SETS) {
            sets[n_sets++] = argv[++i];
        } else if (strcmp(argv[i], "--repeat") == 0 && i + 1 < argc) {
            char *end = NULL;
            long v = strtol(argv[++i], &end, 10);
            if (!end || *end || v < 1 || v > 100) {
                fprintf(stderr, "ives-bench: --repeat takes an integer from 1 to 100\n");
                return 2;
            }
            repeat = (int)v;
        } else if (argv[i][0] != '-' && !path) {
            path = argv[i];
        } else {
            bench_usage();
            return 2;
        }
    }
    if (!path) {
        bench_usage();
        return 2;
    }

    int rc = 1;
    struct ives_err err;
    struct ives_scenario s;
    if (ives_scenario_load(&s, path, sets, n_sets, &err) < 0) {
        fprintf(stderr, "ives-bench: %s\n", err.msg);
        return 1;
    }
    struct ives_run_spec specs[IVES_MAX_RUNS];
    struct controller_gains gains[IVES_NCASES];
    int n = ives_scenario_runs(&s, specs, IVES_MAX_RUNS, &err);
    if (n < 0 || sim_load_gains(&s, gains, &err) < 0) {
        fprintf(stderr, "ives-bench: %s\n", err.msg);
        goto out_free_scenario;
    }
    double x0, x1;
    sim_road_range(&s, &x0, &x1);
    struct road_model *road = NULL;
    double tr0 = ives_clock_s();
    if (road_model_create(&road, &s.road, s.run.speed_mps, x0, x1, &err) < 0) {
        fprintf(stderr, "ives-bench: %s\n", err.msg);
        goto out_free_scenario;
    }
    double road_build = ives_clock_s() - tr0;
    struct sim_run_result *res = calloc((size_t)n, sizeof *res);
    if (!res) {
        fprintf(stderr, "ives-bench: out of memory\n");
        goto out_free_road;
    }

    printf("scenario %s: %d runs of %.2f s simulated, exchange %d us, substep %d us\n", s.run.name, n,
           s.run.duration_s, s.run.exchange_us, s.run.substep_us);
    printf("road profile build: %.1f ms (once, shared by the runs)\n", road_build * 1e3);
    for (int threads = 1; threads <= 2; threads++) {
        double best = 1e30;
        for (int r = 0; r < repeat; r++) {
            for (int i = 0; i < n; i++)
                sim_run_result_free(&res[i]);
            double t0 = ives_clock_s();
            if (sim_run_all(&s, road, specs, gains, res, n, threads, &err) < 0) {
                fprintf(stderr, "ives-bench: %s\n", err.msg);
                goto out_free_results;
            }
            double w = ives_clock_s() - t0;
            if (w < best)
                best = w;
        }
        printf("all %d runs on %d thread%s: best of %d = %.3f s wall\n", n, threads, threads > 1 ? "s" : "",
               repeat, best);
    }
    {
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
    rc = 0;

out_free_results:
    for (int i = 0; i < n; i++)
        sim_run_result_free(&res[i]);
    free(res);
out_free_road:
    road_model_free(road);
out_free_scenario:
    ives_scenario_free(&s);
    return rc;
}
