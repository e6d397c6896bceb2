/*
 * ives_service: the life of every lab executable, so that each service's
 * main.c holds only its model's steps:
 *   signals -> arguments -> scenario (validated as ives-sim does) ->
 *   prepare -> DDS entities -> start line -> handshake -> runs -> end
 *   status -> delete the participant.
 * A service gives its steps as hooks, and this module runs them in either
 * mode (docs/architecture.md):
 *   for every run:  run_begin, prologue (the samples stamped 0), then
 *     lockstep:  boundary(t) for t = 0, P, 2P, ... in simulation time,
 *                each input waited for at its exact stamp;
 *     realtime:  the start barrier, then boundary(k P) in the wall-clock
 *                slot of period k, each input the newest one received;
 *   then epilogue and run_end.
 * The recorder, which has no period, gives one run hook instead.
 * Exit status: 0 when done or stopped by SIGINT/SIGTERM, 1 on an error,
 * 2 on a bad command line.
 */
#ifndef IVES_SERVICE_H
#define IVES_SERVICE_H

#include <stdbool.h>
#include <stdint.h>

#include "ives_exchange.h"
#include "ives_hist.h"
#include "ives_lab.h"
#include "ives_scenario.h"

struct ives_service_ctx {
    enum ives_service self;
    const char *prog;                          /* "ives-road", for messages */
    struct ives_scenario s;
    struct ives_run_spec specs[IVES_MAX_RUNS];
    int n_runs;
    struct ives_exchange x;                    /* base step, steps per run, block sizes, ... */
    bool realtime;                             /* run.mode = realtime */
    bool in_prologue;                          /* between run_begin and the first boundary */
    int64_t period_ns;                         /* this service's period */
    int64_t t0_ns;                             /* real time: the run's common start, CLOCK_MONOTONIC */
    struct ives_hist tau;                      /* real time, the plant: its loop delays of the run */
    struct ives_hist tau_sched;                /* real time, the controller: the delays it scheduled for */
    struct ives_lab_opts opts;
    struct ives_lab *lab;
    void *user;                                /* the service's own state */
};

struct ives_service_ops {
    enum ives_service self;
    const char *extra_usage;                   /* usage lines of its own options, or NULL */
    /* Its own option at argv[*i] (ives_args_opt_fn, called with the context):
     * 1 taken, 0 not its own, -1 bad (err). */
    int (*parse_opt)(struct ives_service_ctx *c, int argc, char **argv, int *i, struct ives_err *err);
    /* After the scenario, before DDS: load what the runs need. */
    int (*prepare)(struct ives_service_ctx *c, struct ives_err *err);
    /* The recorder: every run, its own way; 0, -1 (err) or IVES_LAB_STOPPED. */
    int (*run)(struct ives_service_ctx *c, struct ives_err *err);
    /* The periodic services: 0, -1 (err) or IVES_LAB_STOPPED each. */
    int (*run_begin)(struct ives_service_ctx *c, uint32_t run, struct ives_err *err);
    int (*prologue)(struct ives_service_ctx *c, uint32_t run, struct ives_err *err);
    int (*boundary)(struct ives_service_ctx *c, uint32_t run, int64_t t_ns, struct ives_err *err);
    int (*epilogue)(struct ives_service_ctx *c, uint32_t run, struct ives_err *err);  /* may be NULL */
    void (*run_end)(struct ives_service_ctx *c, uint32_t run);                         /* may be NULL */
    void (*cleanup)(struct ives_service_ctx *c);
};

int ives_service_main(int argc, char **argv, const struct ives_service_ops *ops);

/*
 * An input of the current step, in either mode: in lockstep, the sample of
 * topic t visible at t_ns (the latest stamp <= t_ns on its publisher's
 * grid), waited for; in real time, during the prologue, the sample stamped
 * 0 (waited for), and at a boundary the newest one handed over, or
 * IVES_LAB_NONE. meta may be NULL.
 */
int ives_service_input(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, int64_t t_ns,
                       const void **sample, struct ives_lab_meta *meta, struct ives_err *err);

/* Period of topic t's publisher, ns. */
int64_t ives_topic_period_ns(const struct ives_scenario *s, enum ives_topic t);

/* The stamp of topic t's sample that is visible at boundary t_ns: the latest
 * stamp <= t_ns on its publisher's grid. */
int64_t ives_topic_visible_stamp(const struct ives_scenario *s, enum ives_topic t, int64_t t_ns);

/* The last stamp topic t has in a run of n_steps base steps. */
int64_t ives_topic_last_stamp(const struct ives_service_ctx *c, enum ives_topic t);

/* Whether topic t is published in run r (the control only in ass_dvas runs). */
bool ives_topic_in_run(const struct ives_service_ctx *c, enum ives_topic t, int r);

#endif
