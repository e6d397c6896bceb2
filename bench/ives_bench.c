/*
 * ives-bench: wall time of the Table 2 + Table 3 regeneration and the cost of
 * each model per simulated second, measured on the runs a scenario asks for.
 * A benchmark, not a test: it prints numbers and checks nothing.
 * Usage: ives-bench SCENARIO.ini [--set section.key=value ...] [--repeat N]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ives_args.h"
#include "ives_clock.h"
#include "ives_prepare.h"
#include "ives_scenario.h"
#include "road_model.h"
#include "sim_runner.h"

static void bench_usage(FILE *f)
{
    fprintf(f, "usage: ives-bench SCENARIO.ini [--set section.key=value ...] [--repeat N]\n");
}

static int bench_parse_opt(void *user, int argc, char **argv, int *i, struct ives_err *err)
{
    if (strcmp(argv[*i], "--repeat") != 0)
        return 0;
    long v;
    if (ives_args_int(argc, argv, i, 1, 100, &v, err) < 0)
        return -1;
    *(int *)user = (int)v;
    return 1;
}

int main(int argc, char **argv)
{
    int repeat = 3;
    struct ives_args args;
    int rc = ives_args_main(&args, argc, argv, "ives-bench", true, bench_parse_opt, &repeat, bench_usage);
    if (rc >= 0)
        return rc;
    struct ives_err err;
    rc = 1;
    struct ives_scenario s;
    if (ives_args_load_scenario(&args, &s, &err) < 0) {
        fprintf(stderr, "ives-bench: %s\n", err.msg);
        return 1;
    }
    struct ives_run_spec specs[IVES_MAX_RUNS];
    struct controller_gains gains[IVES_NCASES];
    int n = ives_scenario_prepare(&s, specs, NULL, gains, &err);
    if (n < 0) {
        fprintf(stderr, "ives-bench: %s\n", err.msg);
        goto out_free_scenario;
    }
    struct road_model *road = NULL;
    double tr0 = ives_clock_s();
    if (sim_road_create(&s, &road, &err) < 0) {
        fprintf(stderr, "ives-bench: %s\n", err.msg);
        goto out_free_scenario;
    }
    double road_build = ives_clock_s() - tr0;
    struct ives_run_result *res = calloc((size_t)n, sizeof *res);
    struct sim_run_stats *stats = calloc((size_t)n, sizeof *stats);
    if (!res || !stats) {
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
                ives_run_result_free(&res[i]);
            double t0 = ives_clock_s();
            if (sim_run_all(&s, road, specs, gains, NULL, res, stats, n, threads, &err) < 0) {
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
                model[k] += stats[i].model_wall_s[k];
            sim_s += s.run.duration_s;
            wall += stats[i].wall_s;
            steps += stats[i].cvode_steps;
        }
        printf("cost per simulated second (last repetition, 2 threads, summed over runs):\n");
        for (int k = 0; k < SIM_NMODELS; k++)
            printf("  %-10s %8.2f ms\n", sim_model_name((enum sim_model_id)k), 1e3 * model[k] / sim_s);
        printf("  %-10s %8.2f ms (whole run, incl. setup and recording)\n", "total", 1e3 * wall / sim_s);
        printf("integrator steps per simulated second (plant.integrator): %.0f\n", (double)steps / sim_s);
    }
    rc = 0;

out_free_results:
    for (int i = 0; i < n; i++)
        ives_run_result_free(&res[i]);
    free(stats);
    free(res);
out_free_road:
    road_model_free(road);
out_free_scenario:
    ives_scenario_free(&s);
    return rc;
}
