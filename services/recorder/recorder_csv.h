/*
 * recorder_csv: one CSV file per topic, written as the samples arrive, in
 * SI units (the column names carry them). Array topics are written one row
 * per element, with the element's own time or position. Every row ends with
 * the sample's wall stamps (CLOCK_MONOTONIC ns): when it was produced and
 * when it reached the recorder; the plant state adds tau_real_ns, the
 * control the wall stamp of the state it came from.
 */
#ifndef RECORDER_CSV_H
#define RECORDER_CSV_H

#include <stdint.h>
#include <stdio.h>

#include "ives_err.h"
#include "ives_lab.h"

struct recorder_csv {
    char dir[1100];
    FILE *fp[IVES_NTOPICS];
};

/* Opens dir/<topic>.csv for every topic and writes the header rows. */
int recorder_csv_open(struct recorder_csv *c, const char *dir, struct ives_err *err);
/* Appends sample (the in-memory struct of topic t) of run run_index, with
 * its wall stamps. */
int recorder_csv_write(struct recorder_csv *c, enum ives_topic t, uint32_t run_index,
                       const void *sample, const struct ives_lab_meta *meta, struct ives_err *err);
/* Flushes and closes every file; fails if any write failed. */
int recorder_csv_close(struct recorder_csv *c, struct ives_err *err);

#endif
