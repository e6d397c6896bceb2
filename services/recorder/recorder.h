/*
 * recorder: the state of the recorder component, shared by its lockstep
 * path (recorder_service.c) and its real-time path (recorder_rt.c).
 */
#ifndef RECORDER_H
#define RECORDER_H

#include <stdbool.h>

#include "ives_params.h"
#include "ives_report.h"
#include "ives_run_result.h"
#include "ives_service.h"
#include "recorder_csv.h"

struct recorder {
    const char *json, *outdir;
    char topics_dir[1100], topics_partial[1100];
    struct recorder_csv csv;
    bool csv_open;
    struct controller_gains gains[IVES_NCASES];
    struct ives_run_result *results;
    struct ives_report_out out;        /* the --out files of ives-sim, staged */
    bool incomplete;                   /* real time: plant records were lost */
};

/* Opens run `run`'s result (named by its case and controller; recorder_take.c). */
int recorder_begin_run(struct ives_service_ctx *c, struct recorder *r, uint32_t run, struct ives_err *err);
/* One sample of a run: its topic CSV row, and its records for the results. */
int recorder_take(struct recorder *r, enum ives_topic t, uint32_t run, const void *sample,
                  const struct ives_lab_meta *meta, struct ives_err *err);

/* Every run in real time (recorder_rt.c). */
int recorder_run_realtime(struct ives_service_ctx *c, struct recorder *r, struct ives_err *err);

#endif
