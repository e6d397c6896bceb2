/*
 * sim_runner: one coupled run of every model in one process, with the
 * multi-rate Jacobi exchange that the distributed services use
 * (docs/architecture.md). No DDS here: the exchanged values are passed in
 * memory, in the same structs the topics will carry.
 */
#ifndef SIM_RUNNER_H
#define SIM_RUNNER_H

#include <stddef.h>

#include "controller_model.h"
#include "ives_err.h"
#include "ives_scenario.h"
#include "plant_model.h"
#include "road_model.h"

enum sim_model_id { SIM_ROAD, SIM_SRM, SIM_TIRE, SIM_CONTROLLER, SIM_PLANT, SIM_NMODELS };

struct sim_rms {
    double sma;   /* m/s^2 */
    double ecc;   /* m */
    double rs;    /* m */
    double td;    /* m */
};

struct sim_run_result {
    struct ives_run_spec spec;
    char controller[CONTROLLER_NAME_MAX]; /* gains name or "none" */
    struct sim_rms rms;
    double u_max_abs;                    /* max |u| in the RMS window, N */
    struct plant_record *rec;            /* every record_dt sample */
    size_t n_rec;
    size_t cap_rec;
    double wall_s;                       /* whole run */
    double model_wall_s[SIM_NMODELS];    /* time spent in each model's step */
    long cvode_steps, cvode_rhs, cvode_jac;
    double srm_peak_current_a;
};

/* Names used in logs and the benchmark. */
const char *sim_model_name(enum sim_model_id id);

/* Road range a scenario needs: [x_min, x_max], m. */
void sim_road_range(const struct ives_scenario *s, double *x_min, double *x_max);
/* Look-ahead of the road window, s (docs/architecture.md). */
double sim_road_lookahead_s(const struct ives_scenario *s);

#define SIM_MAX_JOBS 64

/* Runs one run. The road model is shared between runs (read only); gains are
 * those of the run's case (NULL unless ass_dvas). */
int sim_run(const struct ives_scenario *s, const struct road_model *road,
            const struct ives_run_spec *spec, const struct controller_gains *gains,
            struct sim_run_result *res, struct ives_err *err);
void sim_run_result_free(struct sim_run_result *res);
/* Appends n records to res->rec; fails only when out of memory. */
int sim_run_result_append(struct sim_run_result *res, const struct plant_record *rec, size_t n);

/* Runs every spec on `jobs` threads. gains[c - 1] holds the gains of case c
 * (read only, loaded once by the caller). The results do not depend on jobs.
 * On failure every result is freed and err names the failed run. */
int sim_run_all(const struct ives_scenario *s, const struct road_model *road,
                const struct ives_run_spec *specs, const struct controller_gains *gains,
                struct sim_run_result *results, int n_runs, int jobs, struct ives_err *err);

/* Reads the gains file of every case that has one, once, before any run. */
int sim_load_gains(const struct ives_scenario *s, struct controller_gains gains[IVES_NCASES],
                   struct ives_err *err);

/* The records [i0, i1) with rms_start <= t <= rms_end. */
void sim_rms_window(const struct ives_scenario *s, const struct sim_run_result *res, size_t *i0, size_t *i1);

/* RMS of the records with rms_start <= t <= rms_end; fails on an empty window. */
int sim_compute_rms(const struct ives_scenario *s, struct sim_run_result *res, struct ives_err *err);

#endif
