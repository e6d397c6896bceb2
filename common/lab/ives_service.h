/*
 * ives_service: the life of every lab component, so that each service's
 * <x>_service.c holds only its model's steps:
 *   signals -> arguments -> scenario (validated as ives-sim does) ->
 *   prepare -> DDS entities -> start line -> handshake -> runs -> end
 *   status -> delete the participant.
 * A component gives its steps as hooks (struct ives_component), and this
 * module runs them over the DDS transport of its mode (ives_transport.h,
 * docs/architecture.md, "Transports"):
 *   for every run:  the transport's run_begin, run_begin, prologue (the
 *     samples stamped 0), the transport's steps
 *       lockstep:  step(t) for t = 0, P, 2P, ... in simulation time,
 *                  each input waited for at its exact stamp;
 *       realtime:  the start barrier, then step(k P) in the wall-clock
 *                  slot of period k, each input the newest one received;
 *     then epilogue, the transport's run_end and run_end.
 * The same hooks run on the in-process transport, every component in one
 * thread (ives_inproc.h): ives-sim.
 * The recorder, which has no period, gives one run hook instead. A process
 * runs one component (its main.c, ives_component_main) or several, one a
 * thread (ives-container).
 * Exit status, the contract the launcher judges by (docs/architecture.md,
 * "How a service ends"; enum ives_component_exit):
 *   0        done: every run finished;
 *   1        failed, the cause its own (a model, a file, DDS, a timeout
 *            without a peer to blame);
 *   2        a bad command line;
 *   3        stopped by SIGINT or SIGTERM before its runs ended;
 *   10 + s   failed because of peer s (enum ives_service: 10 the road, 11
 *            the srm, 12 the tire, 13 the controller, 14 the plant, 15 the
 *            recorder), which was lost, failed, stopped or was late.
 */
#ifndef IVES_SERVICE_H
#define IVES_SERVICE_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "ives_exchange.h"
#include "ives_exchange_rule.h"
#include "ives_hist.h"
#include "ives_lab.h"
#include "ives_pace.h"
#include "ives_scenario.h"
#include "ives_transport.h"

struct controller_gains;
struct road_model;

/* What a deployment that already holds them hands to its components, so
 * that they are not built again: ives-sim's runs share one road model, and
 * ives-synth simulates gains it has just designed. NULL in a lab process,
 * where each component builds its own from the scenario. */
struct ives_component_given {
    const struct road_model *road;             /* the road's model (read only, may be shared) */
    const struct controller_gains *gains;      /* the controller: the gains of the run's case */
};

struct ives_service_ctx {
    enum ives_service self;
    const char *prog;                          /* "ives-road", for messages */
    FILE *log;                                 /* its messages: stderr, or its own file in a container */
    FILE *out;                                 /* the recorder's tables: stdout */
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
    char sched[96];                            /* real time: the scheduling its thread obtained, in words */
    struct ives_pace pace;                     /* real time: the pacing of the current run */
    struct ives_lab_opts opts;
    struct ives_lab *lab;                      /* the DDS transports' lab; NULL in-process */
    const struct ives_transport *tp;           /* what carries its samples (ives_transport.h) */
    struct ives_inproc *bus;                   /* the in-process transport's slots; NULL over DDS */
    const struct ives_component_given *given;  /* NULL: the component builds its own */
    void *user;                                /* the component's own state (state_size bytes) */
};

/*
 * A component: one service of the lab, as services/<x>/<x>_service.c
 * exports it. Its name, period key, inputs and outputs are its row of the
 * one service table (ives_lab.c, printed in docs/topics.md), named by self.
 * All its state is reached through the context (c->user, state_size bytes,
 * zeroed before its options are parsed and freed after finish), so that
 * several components can share a process (ives-container). The hooks, in
 * the order they are called:
 *   parse_opt (each of its own options), init (after the scenario, before
 *   DDS), then for every run: run_begin, prologue (the samples stamped 0),
 *   step at each of its boundaries (lockstep: in simulation time, each input
 *   waited for at its exact stamp; real time: in the wall-clock slot of the
 *   period, each input the newest one received), epilogue, run_end; and
 *   finish, always, last. The recorder, which has no period, gives run
 *   instead of the per-run hooks. Every hook but parse_opt (1 taken, 0 not
 *   its own, -1 bad: the argument parser's own convention), run_end and
 *   finish returns IVES_RC_OK, IVES_RC_ERROR (err) or IVES_RC_STOPPED; any
 *   may be NULL but step (or run).
 */
struct ives_component {
    enum ives_service self;
    size_t state_size;
    const char *extra_usage;                   /* usage lines of its own options, or NULL */
    /* its own options, each taking one value (NULL-terminated; NULL: none):
     * a container hands each option to the component that owns it */
    const char *const *own_opts;
    /* its own option at argv[*i]: 1 taken, 0 not its own, -1 bad (err) */
    int (*parse_opt)(struct ives_service_ctx *c, int argc, char **argv, int *i, struct ives_err *err);
    ives_return_t (*init)(struct ives_service_ctx *c, struct ives_err *err);
    ives_return_t (*run)(struct ives_service_ctx *c, struct ives_err *err);
    ives_return_t (*run_begin)(struct ives_service_ctx *c, uint32_t run, struct ives_err *err);
    ives_return_t (*prologue)(struct ives_service_ctx *c, uint32_t run, struct ives_err *err);
    ives_return_t (*step)(struct ives_service_ctx *c, uint32_t run, int64_t t_ns, struct ives_err *err);
    ives_return_t (*epilogue)(struct ives_service_ctx *c, uint32_t run, struct ives_err *err);
    void (*run_end)(struct ives_service_ctx *c, uint32_t run);
    void (*finish)(struct ives_service_ctx *c);
    /* the model's own internal steps in the run just stepped (the plant:
     * CVODE's), asked before run_end by the benchmark (NULL: none) */
    long (*internal_steps)(const struct ives_service_ctx *c);
};

enum ives_component_exit {
    IVES_EXIT_DONE = 0,
    IVES_EXIT_FAILED = 1,
    IVES_EXIT_USAGE = 2,
    IVES_EXIT_STOPPED = 3,
    IVES_EXIT_PEER = 10 /* + the peer's enum ives_service */
};

/* main() of a process that runs one component: the signals, --print-topics,
 * then ives_component_run on stderr and stdout. */
int ives_component_main(int argc, char **argv, const struct ives_component *comp);

/* Where a component speaks: its messages, and the recorder's tables. */
struct ives_component_env {
    FILE *log, *out;
};

/* One component's whole life in the calling thread (ives_lab_signals_init
 * done): arguments, scenario, DDS, handshake, runs, end status. Returns its
 * exit status (ives_service.h's top comment). */
int ives_component_run(const struct ives_component *comp, int argc, char **argv,
                       const struct ives_component_env *env);

/*
 * An input of the current step, through the component's transport: in
 * lockstep and in-process, the sample of topic t visible at t_ns (the latest
 * stamp <= t_ns on its publisher's grid, ives_exchange_rule.h), waited for
 * over DDS; in real time, during the prologue, the sample stamped 0 (waited
 * for), and at a boundary the newest one handed over, or IVES_RC_NONE.
 * meta may be NULL.
 */
ives_return_t ives_service_input(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, int64_t t_ns,
                                 const void **sample, struct ives_lab_meta *meta, struct ives_err *err);

/* Publishes the component's sample of topic t for run, stamped by the
 * struct's own t_ns; meta as ives_lab_put takes it (NULL: produced now). */
ives_return_t ives_service_output(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, const void *sample,
                                  const struct ives_lab_meta *meta, struct ives_err *err);

/* Real time only: what ives_service_input would hand over now, without
 * taking it (ives_lab_rt_peek). Elsewhere IVES_RC_NONE. */
ives_return_t ives_service_peek(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, int64_t t_now_ns,
                                struct ives_lab_meta *meta, int64_t *stamp_ns, bool *stale, struct ives_err *err);

#endif
