/*
 * sim_report: what ives-sim (and later the recorder) writes: the Table 2,
 * Table 3 and Fig. 9 text tables, the results JSON, per-run CSV time series,
 * FFTW amplitude spectra and gnuplot PNG figures.
 */
#ifndef SIM_REPORT_H
#define SIM_REPORT_H

#include <stdio.h>

#include "ives_err.h"
#include "ives_scenario.h"
#include "sim_runner.h"

/* Prints Table 2, Table 3 and the Fig. 9 comparison. */
void sim_report_tables(FILE *out, const struct ives_scenario *s,
                       const struct sim_run_result *runs, int n_runs);

/* Writes the results JSON (atomically: a temporary file renamed into place). */
int sim_report_json(const char *path, const struct ives_scenario *s,
                    const struct sim_run_result *runs, int n_runs, struct ives_err *err);

/* Checks, before any run, that --json and --out can be written. */
int sim_report_check_paths(const char *json, const char *outdir, struct ives_err *err);

/* Writes CSV time series, spectra and PNG plots into dir (created if needed). */
int sim_report_outdir(const char *dir, const struct ives_scenario *s,
                      const struct sim_run_result *runs, int n_runs, struct ives_err *err);

/* One-sided amplitude spectrum of y (n samples spaced dt) with FFTW: amp[k]
 * is the amplitude at k / (n dt) Hz for k = 0..n/2, after removing the mean.
 * Returns n/2 + 1. */
int sim_amplitude_spectrum(const double *y, int n, double *amp, struct ives_err *err);

/* Creates dir and its missing parents. */
int sim_report_make_dir(const char *dir, struct ives_err *err);

/* A short file-name stem for run i, e.g. "case4_tau15ms_uemf". */
void sim_run_stem(const struct sim_run_result *r, char *buf, size_t len);

#endif
