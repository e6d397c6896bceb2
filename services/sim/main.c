/*
 * ives-sim: the single-process reference run. Loads a scenario, runs every
 * case the paper's Tables 2 and 3 and Fig. 9 need with all models coupled in
 * one process (the same exchange scheme as the distributed services), and
 * prints the tables. Usage:
 *   ives-sim SCENARIO.ini [--set section.key=value ...] [--json FILE] [--out DIR] [--jobs N]
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "controller_model.h"
#include "ives_err.h"
#include "ives_scenario.h"
#include "road_model.h"
#include "sim_report.h"
#include "sim_runner.h"

#define SIM_MAX_SETS 256

static void usage(FILE *out)
{
    fprintf(out,
            "usage: ives-sim SCENARIO.ini [--set section.key=value ...] [--json FILE] [--out DIR] [--jobs N]\n"
            "  --set    override one scenario key (repeatable)\n"
            "  --json   write the results as JSON (SI units)\n"
            "  --out    write CSV time series, spectra and PNG figures into DIR\n"
            "  --jobs   runs computed in parallel (default: the number of CPUs)\n"
            "  --print-scenario  print the effective scenario and exit\n");
}

int main(int argc, char **argv)
{
    const char *scenario = NULL, *json = NULL, *outdir = NULL;
    const char *sets[SIM_MAX_SETS];
    int n_sets = 0, jobs = (int)sysconf(_SC_NPROCESSORS_ONLN);
    bool print_scenario = false;
    if (jobs < 1)
        jobs = 1;

    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        } else if ((strcmp(a, "--set") == 0 || strcmp(a, "--json") == 0 || strcmp(a, "--out") == 0 ||
                    strcmp(a, "--jobs") == 0) && i + 1 >= argc) {
            fprintf(stderr, "ives-sim: %s needs a value\n", a);
            return 2;
        } else if (strcmp(a, "--set") == 0) {
            if (n_sets >= SIM_MAX_SETS) {
                fprintf(stderr, "ives-sim: more than %d --set options\n", SIM_MAX_SETS);
                return 2;
            }
            sets[n_sets++] = argv[++i];
        } else if (strcmp(a, "--json") == 0) {
            json = argv[++i];
        } else if (strcmp(a, "--out") == 0) {
            outdir = argv[++i];
        } else if (strcmp(a, "--jobs") == 0) {
            char *end = NULL;
            long v = strtol(argv[++i], &end, 10);
            if (!end || *end || v < 1 || v > SIM_MAX_JOBS) {
                fprintf(stderr, "ives-sim: --jobs %s: expected an integer from 1 to %d\n", argv[i], SIM_MAX_JOBS);
                return 2;
            }
            jobs = (int)v;
        } else if (strcmp(a, "--print-scenario") == 0) {
            print_scenario = true;
        } else if (a[0] == '-') {
            fprintf(stderr, "ives-sim: unknown option %s\n", a);
            usage(stderr);
            return 2;
        } else if (!scenario) {
            scenario = a;
        } else {
            fprintf(stderr, "ives-sim: more than one scenario file (%s, %s)\n", scenario, a);
            return 2;
        }
    }
    if (!scenario) {
        usage(stderr);
        return 2;
    }

    int rc = 1;
    struct ives_err err = {{0}};
    struct ives_scenario s;
    if (ives_scenario_load(&s, scenario, sets, n_sets, &err) < 0) {
        fprintf(stderr, "ives-sim: %s\n", err.msg);
        return 1;
    }
    if (print_scenario) {
        cfg_dump(ives_scenario_table(), &s, s.origins, stdout);
        ives_scenario_free(&s);
        return 0;
    }

    if (sim_report_check_paths(json, outdir, &err) < 0) {
        fprintf(stderr, "ives-sim: %s\n", err.msg);
        goto out_free_scenario;
    }
    struct ives_run_spec specs[IVES_MAX_RUNS];
    int n_runs = ives_scenario_runs(&s, specs, IVES_MAX_RUNS, &err);
    if (n_runs < 0) {
        fprintf(stderr, "ives-sim: %s\n", err.msg);
        goto out_free_scenario;
    }
    /* Every gains file is read once, here, before any run starts. */
    struct controller_gains gains[IVES_NCASES];
    if (sim_load_gains(&s, gains, &err) < 0) {
        fprintf(stderr, "ives-sim: %s\n", err.msg);
        goto out_free_scenario;
    }
    double x_min, x_max;
    sim_road_range(&s, &x_min, &x_max);
    struct road_model *road = NULL;
    if (road_model_create(&road, &s.road, s.run.speed_mps, x_min, x_max, &err) < 0) {
        fprintf(stderr, "ives-sim: %s\n", err.msg);
        goto out_free_scenario;
    }
    struct sim_run_result *results = calloc((size_t)n_runs, sizeof *results);
    if (!results) {
        fprintf(stderr, "ives-sim: out of memory\n");
        goto out_free_road;
    }
    if (sim_run_all(&s, road, specs, gains, results, n_runs, jobs, &err) < 0) {
        fprintf(stderr, "ives-sim: %s\n", err.msg);
        goto out_free_results;
    }
    if (json && sim_report_json(json, &s, results, n_runs, &err) < 0) {
        fprintf(stderr, "ives-sim: %s\n", err.msg);
        goto out_free_results;
    }
    if (outdir && sim_report_outdir(outdir, &s, results, n_runs, &err) < 0) {
        fprintf(stderr, "ives-sim: %s\n", err.msg);
        goto out_free_results;
    }
    sim_report_tables(stdout, &s, results, n_runs);
    rc = 0;

out_free_results:
    for (int i = 0; i < n_runs; i++)
        sim_run_result_free(&results[i]);
    free(results);
out_free_road:
    road_model_free(road);
out_free_scenario:
    ives_scenario_free(&s);
    return rc;
}
