/*
 * ives_run_result: what one run of a scenario produced, whoever ran it (the
 * reference runner in one process, or the lab's recorder from the
 * plant_state topic). The records stream through it in time order: each is
 * written to the run's CSV time series (when an --out folder is being
 * written), and the RMS values of Tables 2 and 3 accumulate over the
 * scenario's RMS window in one pass. Only the window's SMA and ECC stay in
 * memory, for their spectrum; a long run costs no more memory than a short
 * one with the same window.
 * Units: m/s^2 (SMA), m (ECC, RS, TD), N, s.
 */
#ifndef IVES_RUN_RESULT_H
#define IVES_RUN_RESULT_H

#include <stddef.h>
#include <stdio.h>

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

/* The largest magnitudes over the whole run (eq. 24's constraints). */
struct ives_peaks {
    double rs;    /* max |z_s - z_ax|, m */
    double td;    /* max |z_ax - z_t|, m */
    double u;     /* max |u|, N */
};

struct ives_run_result {
    struct ives_run_spec spec;
    char controller[CONTROLLER_NAME_MAX]; /* gains name or "none" */
    struct ives_rms rms;
    double u_max_abs;                    /* max |u| in the RMS window, N */
    struct ives_peaks peak;
    size_t n_rec;                        /* records taken */
    size_t n_window;                     /* of them in the RMS window */
    /* while the run goes, between _begin and _end */
    double window_lo_s, window_hi_s;     /* the RMS window, with half a sample of slack */
    double substep_s;                    /* record spacing (the spectrum's sample time) */
    double sum_sq[4];                    /* SMA, ECC, RS, TD squared, summed in time order */
    double *win_sma, *win_ecc;           /* the window's records, for the spectrum */
    size_t win_cap;
    double t_last_s;
    FILE *csv;                           /* the run's time series, NULL when none is written */
    char dir[CFG_PATH_MAX];              /* where its files go ("" for none) */
};

/* The file-name stem of a run, e.g. "case4_tau15ms_uemfon". */
void ives_run_result_stem(const struct ives_run_result *r, char *buf, size_t len);

/* Starts a run: names it (spec, and the controller; NULL for "none") and,
 * when dir is not NULL, opens dir/<stem>.csv for its time series. */
int ives_run_result_begin(struct ives_run_result *res, const struct ives_scenario *s,
                          const struct ives_run_spec *spec, const char *controller, const char *dir,
                          struct ives_err *err);

/* Takes n records, in time order (a record earlier than the last is an
 * error). */
int ives_run_result_append(struct ives_run_result *res, const struct ives_plant_record *rec, size_t n,
                           struct ives_err *err);

/* Ends the run: the RMS values and u_max_abs over the window (an empty
 * window is an error), the spectrum file dir/<stem>_spectrum.csv, and the
 * time series closed. Frees what the run held; rms, peaks and counts stay. */
int ives_run_result_end(struct ives_run_result *res, struct ives_err *err);

/* Frees what a run holds, ended or not (an unfinished time series is closed
 * as it stands). */
void ives_run_result_free(struct ives_run_result *res);

#endif
