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
#include "ives_file.h"
#include "ives_run_result.h"
#include "ives_scenario.h"

/* Prints Table 2, Table 3 and the Fig. 9 comparison. */
void ives_report_tables(FILE *out, const struct ives_scenario *s,
                        const struct ives_run_result *runs, int n_runs);

/* Prints, first, one line for every physics outage of a real-time run
 * (link, start, length) and for every process that missed more than
 * realtime.max_miss_pct of its periods, which make it untrusted; then one
 * for every run that ran passive for part of it (its controller silent, or
 * lost), with its outage windows; nothing when none did. */
void ives_report_outages(FILE *out, const struct ives_scenario *s, const struct ives_run_result *runs, int n_runs);

/* Prints, for every real-time run, its account: per topic the rate, the
 * latency from the wall stamps, the counts; per service its pacing; and the
 * distribution of tau_real. Nothing for lockstep runs. */
void ives_report_realtime(FILE *out, const struct ives_run_result *runs, int n_runs);

/* What a run's outputs must not replace (ives_file_check_not_input). */
struct ives_report_inputs {
    const struct ives_scenario *s;      /* the scenario reported: its file, the files it names, and the
                                           report's own files in --out for its runs; NULL: none */
    const struct ives_file_input *more; /* the run's other inputs (ives-sweep-report's results files) */
    int n_more;
    const char *const *names;           /* the caller's own files in --out, relative to it */
    int n_names;
};

/* Checks, before any run, that --json and --out can be written: the JSON's
 * folder is writable and the file, if it exists, is a regular file (not a
 * symlink, a device or a FIFO: ives_file.h); --out is a writable folder, or
 * can be created, and is not a symlink. And that no output replaces one of
 * the inputs in (NULL: none): neither --json, nor --out, nor any file that
 * would be written into --out (each run's time series, spectrum and tau_real
 * histogram, the figures, and in->names). */
int ives_report_check_paths(const char *json, const char *outdir, const struct ives_report_inputs *in,
                            struct ives_err *err);

/*
 * An --out folder being written. Every file goes to a staging folder inside
 * it first (DIR/.partial<pid>): the runs write their time series and spectra
 * there as they go (ives_run_result_begin's dir), ives_report_save adds the
 * figures and moves everything into DIR, and abort removes it all, so that a
 * failure leaves no partial set of files behind.
 */
struct ives_report_out {
    char dir[CFG_PATH_MAX];
    char staging[CFG_PATH_MAX + 32];   /* "" once finished, or when there is no --out */
    char created[CFG_PATH_MAX];        /* the outermost folder begin created for dir ("" if dir existed),
                                          removed again with dir by abort when they are empty */
};

/* Creates dir (and its missing parents) and the staging folder; dir NULL:
 * nothing is written, and the staging folder is NULL. A failure, here or in
 * abort, removes the folders that were created (dir and its new parents). */
int ives_report_out_begin(struct ives_report_out *o, const char *dir, struct ives_err *err);
const char *ives_report_out_staging(const struct ives_report_out *o);
/*
 * Everything a run writes, put into place together: the gnuplot figures
 * into the staging folder and the JSON (json NULL: none) beside its target,
 * then ives_report_commit. On failure no JSON and no staging folder is left.
 */
int ives_report_save(struct ives_report_out *o, const char *json, const struct ives_scenario *s,
                     const struct ives_run_result *runs, int n_runs, struct ives_err *err);
/* Once everything is written: every target checked (a regular file or
 * nothing), then the staged JSON (json->tmp "": none) and every --out file
 * renamed into place. On failure the staged files are removed and a JSON
 * already renamed is removed again; --out files already moved when a later
 * move fails (a target changed within the moves) stay in DIR. For writers
 * with files of their own too (ives-sweep-report). */
int ives_report_commit(struct ives_report_out *o, struct ives_file_staged *json, struct ives_err *err);
void ives_report_out_abort(struct ives_report_out *o);

/* Runs gnuplot on dir/script, in dir; fails naming the script and the exit. */
int ives_report_gnuplot(const char *dir, const char *script, struct ives_err *err);

/* Creates dir and its missing parents. */
int ives_report_make_dir(const char *dir, struct ives_err *err);

#endif
