/*
 * sim_runner: one coupled run in one process: the lab's five periodic
 * components on the in-process transport (common/lab/ives_inproc.h), with
 * the multi-rate Jacobi exchange the lab uses over DDS (docs/architecture.md).
 * The exchanged values are passed in memory, in the structs the topics carry
 * (common/ives_signals.h). ives-sim, ives-synth's simulated checks and the
 * benchmark run through it.
 */
#ifndef SIM_RUNNER_H
#define SIM_RUNNER_H

#include "ives_err.h"
#include "ives_params.h"
#include "ives_run_result.h"
#include "ives_scenario.h"
#include "road_model.h"

enum sim_model_id { SIM_ROAD, SIM_SRM, SIM_TIRE, SIM_CONTROLLER, SIM_PLANT, SIM_NMODELS };

/* Where a run's wall time went (the benchmark's figures), s. */
struct sim_run_stats {
    double wall_s;                       /* whole run */
    double model_wall_s[SIM_NMODELS];    /* time spent in each model's step */
    long cvode_steps;                    /* CVODE's internal steps */
};

/* Names used in logs and the benchmark. */
const char *sim_model_name(enum sim_model_id id);

#define SIM_MAX_JOBS 64

/* Runs one run. The road model is shared between runs (read only); gains are
 * those of the run's case (NULL unless ass_dvas). The run's time series and
 * spectrum go into dir (NULL: none). stats may be NULL. */
int sim_run(const struct ives_scenario *s, const struct road_model *road,
            const struct ives_run_spec *spec, const struct controller_gains *gains, const char *dir,
            struct ives_run_result *res, struct sim_run_stats *stats, struct ives_err *err);

/* Runs every spec on `jobs` threads. gains[c - 1] holds the gains of case c
 * (read only, loaded once by the caller); stats (may be NULL) has n_runs
 * entries. The results do not depend on jobs. On failure every result is
 * freed and err names the failed run. */
int sim_run_all(const struct ives_scenario *s, const struct road_model *road,
                const struct ives_run_spec *specs, const struct controller_gains *gains, const char *dir,
                struct ives_run_result *results, struct sim_run_stats *stats, int n_runs, int jobs,
                struct ives_err *err);

/* One run of a list: its road (read only, may be shared), spec and gains
 * (NULL unless ass_dvas). */
struct sim_job {
    const struct road_model *road;
    const struct ives_run_spec *spec;
    const struct controller_gains *gains;
};

/* Runs every job on `threads` threads (results[i] is jobs[i]'s), as
 * sim_run_all does; the results do not depend on threads. */
int sim_run_jobs(const struct ives_scenario *s, const struct sim_job *jobs, const char *dir,
                 struct ives_run_result *results, struct sim_run_stats *stats, int n_runs, int threads,
                 struct ives_err *err);

/* The road model a scenario's runs need: built over the exchange's road range. */
int sim_road_create(const struct ives_scenario *s, struct road_model **road, struct ives_err *err);

/* What the lab's services make of a scenario before and as its runs begin,
 * made and freed, for deploy/ives-lab's check before it starts a process
 * (ives-sim --print-scenario): the road (ives-road's prepare), and for each
 * run its plant, tyre, drive and controller, whose parameters are checked
 * only there (an srm.i_band_a wider than srm.i_max_a, a tyre singular at the
 * set speed). specs and gains as ives_scenario_prepare gives them. */
int sim_check(const struct ives_scenario *s, const struct ives_run_spec *specs, int n_runs,
              const struct controller_gains *gains, struct ives_err *err);

#endif
