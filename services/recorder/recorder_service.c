/*
 * recorder_service: the recorder component; subscribes to every topic of a lab run. It writes one CSV
 * per topic (--out DIR/topics/), rebuilds each run's plant records from the
 * plant_state samples and writes the same tables, results JSON (--json) and
 * --out files as ives-sim (common/scenario/ives_report.c), and counts the
 * samples lost or late on each topic from their sequence numbers.
 *
 * In lockstep it takes the samples in stamp order, topic by topic, so its
 * own queues hold about one step's worth; what it has not taken yet waits in
 * the DDS reader caches. A lost sample is counted and skipped. In real time
 * it takes every sample as it arrives, and the services' statistics of each
 * run (recorder_rt.c). Either way the records stream to the files and the
 * RMS accumulate in one pass, so its memory does not grow with the run.
 */
#include "recorder_service.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ives_clock.h"
#include "ives_gains.h"
#include "recorder.h"

static int recorder_parse_opt(struct ives_service_ctx *c, int argc, char **argv, int *i,
                              struct ives_err *err)
{
    struct recorder *r = c->user;
    const char *a = argv[*i];
    if (strcmp(a, "--json") != 0 && strcmp(a, "--out") != 0)
        return 0;
    if (*i + 1 >= argc)
        return ives_err_set(err, "%s needs a value", a);
    if (strcmp(a, "--json") == 0)
        r->json = argv[++*i];
    else
        r->outdir = argv[++*i];
    return 1;
}

static ives_return_t recorder_init(struct ives_service_ctx *c, struct ives_err *err)
{
    struct recorder *r = c->user;
    /* its own files in --out, besides the report's: the topic CSVs */
    char names[2 * IVES_NTOPICS][96];
    const char *name[2 * IVES_NTOPICS];
    for (int i = 0; i < 2 * IVES_NTOPICS; i++) {
        snprintf(names[i], sizeof names[i], "%s/%s.csv", i < IVES_NTOPICS ? "topics" : "topics.incomplete",
                 ives_topic_name((enum ives_topic)(i % IVES_NTOPICS)));
        name[i] = names[i];
    }
    const struct ives_report_inputs in = {.s = &c->s, .names = name, .n_names = 2 * IVES_NTOPICS};
    if (ives_report_check_paths(r->json, r->outdir, &in, err) < 0 || ives_gains_load_cases(&c->s, r->gains, err) < 0)
        return -1;
    r->results = calloc((size_t)c->n_runs, sizeof *r->results);
    if (!r->results)
        return ives_err_set(err, "out of memory");
    if (!r->outdir)
        return 0;
    if (ives_report_out_begin(&r->out, r->outdir, err) < 0)
        return -1;
    /* The topic CSVs are written as the run goes, into topics.incomplete/;
     * they become topics/ only when the run completes. */
    snprintf(r->topics_dir, sizeof r->topics_dir, "%s/topics", r->outdir);
    snprintf(r->topics_partial, sizeof r->topics_partial, "%s/topics.incomplete", r->outdir);
    if (ives_report_make_dir(r->topics_partial, err) < 0 ||
        recorder_csv_open(&r->csv, r->topics_partial, err) < 0)
        return -1;
    r->csv_open = true;
    return 0;
}

/* Every sample of run `run` in lockstep, in stamp order. */
static int recorder_take_run(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct recorder *r = c->user;
    if (recorder_begin_run(c, r, run, err) < 0)
        return -1;
    /* each topic's grid in this run: period and last stamp (-1: not in it) */
    int64_t period[IVES_NTOPICS], last[IVES_NTOPICS], t_end = 0;
    for (int t = 0; t < IVES_NTOPICS; t++) {
        period[t] = ives_topic_period_ns(&c->s, (enum ives_topic)t);
        last[t] = ives_topic_in_run(c, (enum ives_topic)t, (int)run) ? ives_topic_last_stamp(c, (enum ives_topic)t) : -1;
        if (last[t] > t_end)
            t_end = last[t];
    }
    for (int64_t ts = 0; ts <= t_end; ts += c->x.h_ns) {
        for (int t = 0; t < IVES_NTOPICS; t++) {
            enum ives_topic topic = (enum ives_topic)t;
            if (ts > last[t] || ts % period[t] != 0)
                continue;
            const void *sample;
            struct ives_lab_meta meta;
            int rc = ives_lab_get(c->lab, topic, run, ts, true, &sample, &meta, err);
            if (rc == IVES_RC_MISSING)
                continue;
            if (rc != 0)
                return rc;
            if (recorder_take(r, topic, run, sample, &meta, err) < 0)
                return -1;
        }
    }
    return ives_run_result_end(&r->results[run], err);
}

static void recorder_print_counts(const struct ives_service_ctx *c, FILE *out)
{
    fprintf(out, "Topics at the recorder, from their copies (lost and late from sequence numbers; foreign: "
            "dropped, from a writer not of the topic's publisher; foreign writers: such writers met on the topic "
            "or its copy)\n");
    fprintf(out, "%-18s | %10s | %8s | %8s | %8s | %15s\n", "topic", "received", "lost", "late", "foreign",
            "foreign writers");
    for (int t = 0; t < IVES_NTOPICS; t++) {
        struct ives_lab_counts k;
        ives_lab_counts(c->lab, (enum ives_topic)t, &k);
        fprintf(out, "%-18s | %10llu | %8llu | %8llu | %8llu | %15llu\n", ives_topic_name((enum ives_topic)t),
                (unsigned long long)k.received, (unsigned long long)k.lost, (unsigned long long)k.late,
                (unsigned long long)k.foreign, (unsigned long long)k.foreign_writers);
    }
    fprintf(out, "%-18s | %10s | %8s | %8s | %8llu | %15s\n", "forged statuses", "", "", "",
            (unsigned long long)ives_lab_forged_statuses(c->lab), "");
    if (c->opts.observers > 0) {
        char obs[1024];
        int n = ives_lab_observers_text(c->lab, obs, sizeof obs);
        fprintf(out, "Observers (readers outside the lab that the start waited for, --observers %d): %d: %s\n",
                c->opts.observers, n, obs);
    }
    fprintf(out, "\n");
}

/* Why a run's results cannot be trusted, or "" when they can: what the
 * recorder saw of the topics, and in real time what the services' accounts
 * say of the physics and of the pacing. */
static void recorder_distrust(const struct ives_service_ctx *c, const struct recorder *r, char *why, size_t size)
{
    struct ives_lab_counts k[IVES_NTOPICS];
    for (int t = 0; t < IVES_NTOPICS; t++)
        ives_lab_counts(c->lab, (enum ives_topic)t, &k[t]);
    ives_lab_distrust(k, IVES_NTOPICS, ives_lab_forged_statuses(c->lab), ives_lab_foreign_writers(c->lab),
                      c->realtime, why, size);
    ives_rt_distrust(&c->s, r->results, c->n_runs, why, size);
}

static int recorder_finish_topics(struct recorder *r, struct ives_err *err)
{
    if (!r->csv_open)
        return 0;
    r->csv_open = false;
    if (recorder_csv_close(&r->csv, err) < 0)
        return -1;
    /* replace an earlier run's topics/ */
    for (int t = 0; t < IVES_NTOPICS; t++) {
        char old[1200];
        snprintf(old, sizeof old, "%s/%s.csv", r->topics_dir, ives_topic_name((enum ives_topic)t));
        remove(old);
    }
    remove(r->topics_dir);
    if (rename(r->topics_partial, r->topics_dir) != 0)
        return ives_err_set(err, "%s: cannot rename to %s: %s", r->topics_partial, r->topics_dir,
                            strerror(errno));
    return 0;
}

static ives_return_t recorder_run(struct ives_service_ctx *c, struct ives_err *err)
{
    struct recorder *r = c->user;
    const double wall0 = ives_clock_s();
    if (c->realtime) {
        int rc = recorder_run_realtime(c, r, err);
        if (rc != 0)
            return rc;
    }
    for (uint32_t run = 0; run < (uint32_t)c->n_runs && !c->realtime; run++) {
        int rc = recorder_take_run(c, run, err);
        if (rc != 0)
            return rc;
    }
    /* From the end of the start handshake to the last sample of the last run. */
    const double wall = ives_clock_s() - wall0;
    const double sim_s = c->n_runs * c->x.n_steps * c->x.h_ns * 1e-9;
    fprintf(c->log, "ives-recorder: %g s simulated in %.3f s after the start handshake: %.2f x real "
            "time, %.1f us per exchange step (%lld steps)\n", sim_s, wall, sim_s / wall,
            wall / (double)(c->n_runs * c->x.n_steps) * 1e6, (long long)(c->n_runs * c->x.n_steps));
    char distrust[1024];
    recorder_distrust(c, r, distrust, sizeof distrust);
    const char *verdict = "NOT TRUSTED";
    if (!distrust[0] && r->incomplete) {
        verdict = "INCOMPLETE";
        snprintf(distrust, sizeof distrust, "the recorder lost plant_state samples, so the RMS values above "
                 "miss their records (see the recorder_lost counts)");
    }
    /* results that cannot be trusted are printed with the reason, and no
     * file presents them as results */
    if (!distrust[0] && (recorder_finish_topics(r, err) < 0 ||
                         ives_report_save(&r->out, r->json, &c->s, r->results, c->n_runs, err) < 0))
        return -1;
    /* first: the runs that ran passive for part of them are not their controllers' */
    ives_report_outages(c->out, &c->s, r->results, c->n_runs);
    ives_report_tables(c->out, &c->s, r->results, c->n_runs);
    recorder_print_counts(c, c->out);
    ives_report_realtime(c->out, r->results, c->n_runs);
    if (distrust[0])
        fprintf(c->out, "%s: %s; no --json or --out results were written\n", verdict, distrust);
    fflush(c->out);
    return distrust[0] ? ives_err_set(err, "the results are %s: %s", verdict, distrust) : 0;
}

static void recorder_finish(struct ives_service_ctx *c)
{
    struct recorder *r = c->user;
    struct ives_err err;
    if (r->csv_open)
        (void)recorder_csv_close(&r->csv, &err); /* flushed; stays in topics.incomplete/ */
    if (r->results)
        for (int i = 0; i < c->n_runs; i++)
            ives_run_result_free(&r->results[i]);
    free(r->results);
    ives_report_out_abort(&r->out);
}

static const char *const recorder_opts[] = {"--json", "--out", NULL};

const struct ives_component ives_recorder_component = {
    .self = IVES_S_RECORDER,
    .state_size = sizeof(struct recorder),
    .extra_usage = "  --json FILE   write the results as JSON (as ives-sim)\n"
                   "  --out DIR     CSV per topic in DIR/topics/, and ives-sim's --out files\n",
    .own_opts = recorder_opts,
    .parse_opt = recorder_parse_opt,
    .init = recorder_init,
    .run = recorder_run,
    .finish = recorder_finish,
};
