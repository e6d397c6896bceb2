/*
 * ives_report: what ives-sim and the lab's recorder write, from the same
 * run results: the Table 2, Table 3 and Fig. 9 text tables, the results
 * JSON, per-run CSV time series, FFTW amplitude spectra and gnuplot PNG
 * figures. Units in files are SI.
 */
#ifndef IVES_REPORT_H
#define IVES_REPORT_H

#include <stdio.h>

#include "ives_err.h"
#include "ives_run_result.h"
#include "ives_scenario.h"

/* Prints Table 2, Table 3 and the Fig. 9 comparison. */
void ives_report_tables(FILE *out, const struct ives_scenario *s,
                        const struct ives_run_result *runs, int n_runs);

/* Writes the results JSON (atomically: a temporary file renamed into place). */
int ives_report_json(const char *path, const struct ives_scenario *s,
                     const struct ives_run_result *runs, int n_runs, struct ives_err *err);

/* Checks, before any run, that --json and --out can be written. */
int ives_report_check_paths(const char *json, const char *outdir, struct ives_err *err);

/* Writes CSV time series, spectra and PNG plots into dir (created if needed). */
int ives_report_outdir(const char *dir, const struct ives_scenario *s,
                       const struct ives_run_result *runs, int n_runs, struct ives_err *err);

/* Creates dir and its missing parents. */
int ives_report_make_dir(const char *dir, struct ives_err *err);

#endif
