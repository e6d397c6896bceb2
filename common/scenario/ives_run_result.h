/*
 * ives_run_result: what one run of a scenario produced, whoever ran it (the
 * reference runner in one process, or the lab's recorder from the
 * plant_state topic): the plant records, the RMS values of Tables 2 and 3
 * over the scenario's RMS window, and the largest |u| in it.
 * Units: m/s^2 (SMA), m (ECC, RS, TD), N.
 */
#ifndef IVES_RUN_RESULT_H
#define IVES_RUN_RESULT_H

#include <stddef.h>

#include "ives_err.h"
#include "ives_params.h"
#include "ives_scenario.h"
#include "ives_signals.h"

struct ives_rms {
    double sma;   /* m/s^2 */
    double ecc;   /* m */
    double rs;    /* m */
    double td;    /* m */
};

struct ives_run_result {
    struct ives_run_spec spec;
    char controller[CONTROLLER_NAME_MAX]; /* gains name or "none" */
    struct ives_rms rms;
    double u_max_abs;                    /* max |u| in the RMS window, N */
    struct ives_plant_record *rec;       /* every run.substep_us */
    size_t n_rec;
    size_t cap_rec;
};

/* Empties res and names its run: spec, and the controller (NULL: "none"). */
void ives_run_result_init(struct ives_run_result *res, const struct ives_run_spec *spec,
                          const char *controller);
/* Appends n records; fails only when out of memory. */
int ives_run_result_append(struct ives_run_result *res, const struct ives_plant_record *rec, size_t n);
void ives_run_result_free(struct ives_run_result *res);

/* The records [i0, i1) with rms_start <= t <= rms_end. */
void ives_run_result_rms_window(const struct ives_scenario *s, const struct ives_run_result *res,
                                size_t *i0, size_t *i1);

/* Sets rms and u_max_abs from the records of the RMS window; fails on an
 * empty window. */
int ives_run_result_rms(const struct ives_scenario *s, struct ives_run_result *res,
                        struct ives_err *err);

#endif
