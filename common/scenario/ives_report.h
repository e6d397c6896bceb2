/*
 * ives_report: what ives-sim and the lab's recorder write, from the same
 * run results: the Table 2, Table 3 and Fig. 9 text tables, the results
 * JSON, per-run CSV time series, FFTW amplitude spectra and gnuplot PNG
 * figures. The runs' own files (time series, spectra) are written by
 * ives_run_result as the runs go. Units in files are SI.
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

/* Prints, for every real-time run, its account: per topic the rate, the
 * latency from the wall stamps, the counts; per service its pacing; and the
 * distribution of tau_real. Nothing for lockstep runs. */
void ives_report_realtime(FILE *out, const struct ives_run_result *runs, int n_runs);

/* Writes the results JSON (atomically: a temporary file renamed into place). */
int ives_report_json(const char *path, const struct ives_scenario *s,
                     const struct ives_run_result *runs, int n_runs, struct ives_err *err);

/* Checks, before any run, that --json and --out can be written. */
int ives_report_check_paths(const char *json, const char *outdir, struct ives_err *err);

/*
 * An --out folder being written. Every file goes to a staging folder inside
 * it first (DIR/.partial<pid>): the runs write their time series and spectra
 * there as they go (ives_run_result_begin's dir), finish adds the figures and
 * moves everything into DIR, and abort removes it all, so that a failure
 * leaves no partial set of files behind.
 */
struct ives_report_out {
    char dir[CFG_PATH_MAX];
    char staging[CFG_PATH_MAX + 32];   /* "" once finished, or when there is no --out */
};

/* Creates dir (and its missing parents) and the staging folder; dir NULL:
 * nothing is written, and the staging folder is NULL. */
int ives_report_out_begin(struct ives_report_out *o, const char *dir, struct ives_err *err);
const char *ives_report_out_staging(const struct ives_report_out *o);
/* The gnuplot figures of the runs, then every file into place. */
int ives_report_out_finish(struct ives_report_out *o, const struct ives_scenario *s,
                           const struct ives_run_result *runs, int n_runs, struct ives_err *err);
void ives_report_out_abort(struct ives_report_out *o);

/* Runs gnuplot on dir/script, in dir; fails naming the script and the exit. */
int ives_report_gnuplot(const char *dir, const char *script, struct ives_err *err);

/* Creates dir and its missing parents. */
int ives_report_make_dir(const char *dir, struct ives_err *err);

#endif
