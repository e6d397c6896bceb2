/*
 * ives-sim: the single-process reference run. Loads a scenario, runs every
 * case the paper's Tables 2 and 3 and Fig. 9 need with all models coupled in
 * one process (the same exchange scheme as the distributed services), and
 * prints the tables. Usage:
 *   ives-sim SCENARIO.ini [--set section.key=value ...] [--json FILE] [--out DIR] [--jobs N]
 *   ives-sim SCENARIO.ini --print-scenario | --print-runs table|json
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ives_args.h"
#include "ives_err.h"
#include "ives_prepare.h"
#include "ives_report.h"
#include "ives_scenario.h"
#include "road_model.h"
#include "sim_runner.h"
#include "sim_runs.h"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: ives-sim SCENARIO.ini [--set section.key=value ...] [--json FILE] [--out DIR] [--jobs N]\n"
            "  --set    override one scenario key (repeatable)\n"
            "  --json   write the results as JSON (SI units)\n"
            "  --out    write CSV time series, spectra and PNG figures into DIR\n"
            "  --jobs   runs computed in parallel (default: the number of CPUs)\n"
            "  --print-scenario  check the scenario, the files it names (and --json, --out), print it and exit\n"
            "  --print-runs table|json  print every run (run_index, case, structure, gains, tau, each topic's period\n"
            "           and samples) and the scenario hash, and exit (docs/protocol.md)\n");
}

struct sim_opts {
    const char *json, *outdir;
    int jobs;
    bool print_scenario;
    int print_runs;   /* -1: no; else enum sim_runs_format */
};

static int sim_parse_opt(void *user, int argc, char **argv, int *i, struct ives_err *err)
{
    struct sim_opts *o = user;
    const char *a = argv[*i];
    if (strcmp(a, "--json") == 0)
        return ives_args_value(argc, argv, i, &o->json, err) < 0 ? -1 : 1;
    if (strcmp(a, "--out") == 0)
        return ives_args_value(argc, argv, i, &o->outdir, err) < 0 ? -1 : 1;
    if (strcmp(a, "--jobs") == 0) {
        long v;
        if (ives_args_int(argc, argv, i, 1, SIM_MAX_JOBS, &v, err) < 0)
            return -1;
        o->jobs = (int)v;
        return 1;
    }
    if (strcmp(a, "--print-scenario") == 0) {
        o->print_scenario = true;
        return 1;
    }
    if (strcmp(a, "--print-runs") == 0) {
        const char *v;
        if (ives_args_value(argc, argv, i, &v, err) < 0)
            return -1;
        if (strcmp(v, "table") != 0 && strcmp(v, "json") != 0)
            return ives_err_set(err, "--print-runs %s: expected table or json", v);
        o->print_runs = strcmp(v, "json") == 0 ? SIM_RUNS_JSON : SIM_RUNS_TABLE;
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    struct sim_opts o = {.jobs = (int)sysconf(_SC_NPROCESSORS_ONLN), .print_runs = -1};
    if (o.jobs < 1)
        o.jobs = 1;
    struct ives_args args;
    int rc = ives_args_main(&args, argc, argv, "ives-sim", true, sim_parse_opt, &o, usage);
    if (rc >= 0)
        return rc;
    const char *json = o.json, *outdir = o.outdir;

    rc = 1;
    struct ives_err err = {{0}, 0};
    struct ives_scenario s;
    if (ives_args_load_scenario(&args, &s, &err) < 0) {
        fprintf(stderr, "ives-sim: %s\n", err.msg);
        return 1;
    }
    /* what every lab service checks before it joins the lab; every gains
     * file is read once, here, before any run starts */
    struct ives_run_spec specs[IVES_MAX_RUNS];
    struct controller_gains gains[IVES_NCASES];
    uint64_t hash = 0;
    int n_runs = ives_scenario_prepare(&s, specs, &hash, gains, &err);
    if (n_runs < 0) {
        fprintf(stderr, "ives-sim: %s\n", err.msg);
        goto out_free_scenario;
    }
    if (o.print_runs >= 0) {
        if (sim_print_runs(stdout, &s, specs, n_runs, gains, hash, (enum sim_runs_format)o.print_runs, &err) < 0) {
            fprintf(stderr, "ives-sim: %s\n", err.msg);
            goto out_free_scenario;
        }
        rc = fflush(stdout) == 0 ? 0 : 1;
        goto out_free_scenario;
    }
    if (o.print_scenario) {
        /* deploy/ives-lab checks a scenario with this before it starts a
         * process: all that the services check of it, up to the models they
         * make as each run begins (sim_check), and --json and --out, when
         * given (nothing is written) */
        if (sim_check(&s, specs, n_runs, gains, &err) < 0 ||
            ives_report_check_paths(json, outdir, &(struct ives_report_inputs){.s = &s}, &err) < 0) {
            fprintf(stderr, "ives-sim: %s\n", err.msg);
            goto out_free_scenario;
        }
        cfg_dump(ives_scenario_table(), &s, s.origins, stdout);
        rc = 0;
        goto out_free_scenario;
    }
    if (s.run.mode == IVES_MODE_REALTIME) {
        fprintf(stderr, "ives-sim: %s: run.mode = realtime runs only in the lab (deploy/ives-lab run); "
                "ives-sim computes in simulation time: --set run.mode=lockstep for its reference\n",
                cfg_where(ives_scenario_table(), s.origins, "run", "mode"));
        goto out_free_scenario;
    }

    if (ives_report_check_paths(json, outdir, &(struct ives_report_inputs){.s = &s}, &err) < 0) {
        fprintf(stderr, "ives-sim: %s\n", err.msg);
        goto out_free_scenario;
    }
    struct road_model *road = NULL;
    if (sim_road_create(&s, &road, &err) < 0) {
        fprintf(stderr, "ives-sim: %s\n", err.msg);
        goto out_free_scenario;
    }
    struct ives_run_result *results = calloc((size_t)n_runs, sizeof *results);
    if (!results) {
        fprintf(stderr, "ives-sim: out of memory\n");
        goto out_free_road;
    }
    struct ives_report_out out;
    if (ives_report_out_begin(&out, outdir, &err) < 0) {
        fprintf(stderr, "ives-sim: %s\n", err.msg);
        goto out_free_results;
    }
    if (sim_run_all(&s, road, specs, gains, ives_report_out_staging(&out), results, NULL, n_runs, o.jobs,
                    &err) < 0 ||
        ives_report_save(&out, json, &s, results, n_runs, &err) < 0) {
        fprintf(stderr, "ives-sim: %s\n", err.msg);
        ives_report_out_abort(&out);
        goto out_free_results;
    }
    ives_report_tables(stdout, &s, results, n_runs);
    rc = 0;

out_free_results:
    for (int i = 0; i < n_runs; i++)
        ives_run_result_free(&results[i]);
    free(results);
out_free_road:
    road_model_free(road);
out_free_scenario:
    ives_scenario_free(&s);
    return rc;
}
