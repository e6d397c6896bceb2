/*
 * recorder_csv: one CSV file per topic, written as the samples arrive, in
 * SI units (the column names carry them). Array topics are written one row
 * per element, with the element's own time or position. Every row ends with
 * the sample's wall stamps (CLOCK_MONOTONIC ns): when it was produced and
 * when it reached the recorder; the plant state adds tau_real_ns, the
 * control the wall stamp of the state it came from.
 *
 * Rows collect in a buffer of the module's own, written with write(2) only
 * at row boundaries: a recorder killed in mid-run leaves files of whole
 * rows (topics.incomplete/), never one cut at a stdio buffer's edge.
 */
#ifndef RECORDER_CSV_H
#define RECORDER_CSV_H

#include <stddef.h>
#include <stdint.h>

#include "ives_err.h"
#include "ives_lab.h"

/* Bytes of rows held per topic before they are written (whole rows). */
#define RECORDER_CSV_BUF (64 * 1024)
/* The longest row (the tyre block's: 16 numbers), with room to spare. */
#define RECORDER_CSV_ROW_MAX 1024

struct recorder_csv {
    char dir[1100];
    int fd[IVES_NTOPICS];          /* -1: not open */
    char *buf[IVES_NTOPICS];       /* RECORDER_CSV_BUF bytes each */
    size_t used[IVES_NTOPICS];
};

/* Opens dir/<topic>.csv for every topic and writes the header rows. dir
 * must be a folder of its own (not a symlink); the files are created
 * without following a symlink. */
int recorder_csv_open(struct recorder_csv *c, const char *dir, struct ives_err *err);
/* Appends sample (the in-memory struct of topic t) of run run_index, with
 * its wall stamps. */
int recorder_csv_write(struct recorder_csv *c, enum ives_topic t, uint32_t run_index,
                       const void *sample, const struct ives_lab_meta *meta, struct ives_err *err);
/* Writes what is held and closes every file; fails if any write failed. */
int recorder_csv_close(struct recorder_csv *c, struct ives_err *err);

#endif
