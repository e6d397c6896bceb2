/*
 * ives_lab: what every lab service shares over Cyclone DDS.
 *
 *  - One table of the topics (name, IDL type, publisher, subscribers) and one
 *    of the services (inputs, outputs, period), in ives_lab.c: the only place
 *    that says who talks to whom (docs/topics.md prints the same table).
 *  - The DDS entities and their QoS: one participant per service (several in a container), in the run's
 *    partition, on the run's domain; deleting it frees everything.
 *  - The start handshake and the lockstep wait of docs/architecture.md:
 *    ives_lab_get() returns the sample of an input stamped exactly t_ns for a
 *    run, waiting for it, and fails with a message naming the service that is
 *    gone, failed or late, instead of hanging.
 *  - Clean shutdown: SIGINT and SIGTERM are taken by a sigwait thread that
 *    triggers the waitset's guard condition.
 *
 * Samples are handed out in the in-memory structs of common/ives_signals.h,
 * checked for NaN, Inf and sizes on arrival. Times are integer ns.
 */
#ifndef IVES_LAB_H
#define IVES_LAB_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "ives_err.h"
#include "ives_signals.h"

enum ives_topic {
    IVES_T_PLANT_STATE,
    IVES_T_ROAD_WINDOW,
    IVES_T_SRM_BLOCK,
    IVES_T_TIRE_BLOCK,
    IVES_T_CONTROL,
    IVES_NTOPICS
};

enum ives_service {
    IVES_S_ROAD,
    IVES_S_SRM,
    IVES_S_TIRE,
    IVES_S_CONTROLLER,
    IVES_S_PLANT,
    IVES_S_RECORDER,
    IVES_NSERVICES
};

#define IVES_RUN_ID_MAX 48

/*
 * The lab's one return code, as dds_return_t is Cyclone DDS's: every
 * function of the lab and every component hook that can end otherwise than
 * by success or failure returns one of these, each with one meaning
 * wherever it comes from.
 */
typedef enum ives_return {
    IVES_RC_ERROR = -1,  /* failed: err says why */
    IVES_RC_OK = 0,      /* done (a sample got, taken, put) */
    IVES_RC_STOPPED = 1, /* a signal arrived: stop cleanly */
    IVES_RC_MISSING = 2, /* (allow_missing) the sample asked for was lost: a later one came */
    IVES_RC_NONE = 3     /* no sample there: none waiting, or (real time) none of this run yet */
} ives_return_t;

/* The plant_state topic in memory: the state at t_ns and the records of the
 * exchange step that ended at t_ns. */
struct ives_plant_msg {
    struct ives_plant_state st;
    int n_rec;
    struct ives_plant_record rec[IVES_BLOCK_MAX];
};

/* Deployment options every service takes besides the scenario. */
struct ives_lab_opts {
    char run_id[IVES_RUN_ID_MAX]; /* key and partition of every sample */
    int domain;                   /* DDS domain id, -1: the configuration's default */
    double timeout_s;             /* longest wait for any one input or for the start */
    FILE *log;                    /* where the lab speaks for the service: stderr, or its file in a container */
    unsigned external;            /* --external: the services (bit per enum ives_service) that are not the
                                     lab's own programs, which write their topics only (no copy) */
    int observers;                /* --observers: readers' participants outside the lab that the start
                                     waits for (ives_lab_observers.c) */
};

/* Parses the options shared by every lab executable at argv[*i]: --run-id,
 * --domain, --timeout, --external, --observers. Returns 1 if argv[*i] was one (and advances *i), 0 if
 * not, -1 on a bad value (err says why). */
int ives_lab_parse_opt(struct ives_lab_opts *o, int argc, char **argv, int *i, struct ives_err *err);
void ives_lab_opts_default(struct ives_lab_opts *o);
/* The usage lines of those options. */
extern const char ives_lab_opts_usage[];

const char *ives_topic_name(enum ives_topic t);
/* The size of topic t's in-memory struct (common/ives_signals.h), bytes. */
size_t ives_topic_mem_size(enum ives_topic t);
const char *ives_service_name(enum ives_service s);
/* The service that publishes topic t. */
enum ives_service ives_topic_publisher(enum ives_topic t);
/* Whether service s reads / writes topic t. */
bool ives_service_reads(enum ives_service s, enum ives_topic t);
bool ives_service_writes(enum ives_service s, enum ives_topic t);
/* Whether topic t read by consumer is a physics link: a coupling inside the
 * one car (road -> tire, plant -> srm and tire, srm and tire -> plant),
 * which in reality has no latency; its staleness in real time is a physics
 * outage, and the run is not trusted. */
bool ives_link_is_physics(enum ives_topic t, enum ives_service consumer);

/* Prints every topic service s publishes and subscribes, in both modes, one
 * "publish TOPIC" or "subscribe TOPIC" a line: the DDS permissions it needs
 * (deploy/ives-pki, docs/security.md). */
void ives_lab_print_topics(FILE *out, enum ives_service s);

struct ives_scenario;
/* A service's period in base steps (1 for the plant, 0 for the recorder,
 * which has none), and the scenario key that sets it (NULL: none). */
int ives_service_period_steps(const struct ives_scenario *s, enum ives_service svc);
const char *ives_service_period_key(enum ives_service svc);

struct ives_lab;

/* Signals first: blocks SIGINT and SIGTERM in every thread (call before any
 * other thread exists) and starts the thread that waits for them. */
int ives_lab_signals_init(struct ives_err *err);
/* Stops every service of this process as a signal would, because service
 * failed did (a container's component: its siblings must not wait for it
 * until --timeout); and whether a stop was that, not a signal (*failed:
 * which). */
void ives_lab_stop_process(enum ives_service failed);
bool ives_lab_stopped_by_process(enum ives_service *failed);

/* Creates the participant, topics, readers and writers of service self.
 * realtime: run.mode = realtime (bounded reader histories, run statistics). */
int ives_lab_open(struct ives_lab **out, enum ives_service self, const struct ives_lab_opts *o,
                  uint64_t scenario_hash, bool realtime, struct ives_err *err);

/* Writes the one start line: service, run, domain, pid, scenario hash, rate, inputs, outputs. */
void ives_lab_log_start(const struct ives_lab *l, FILE *out, const char *rate);

/*
 * The start handshake (docs/architecture.md): waits until every writer has
 * matched the readers of every subscribing service and every reader its
 * writer, announces READY, then waits for READY from every other service.
 */
ives_return_t ives_lab_handshake(struct ives_lab *l, struct ives_err *err);


/* What the lab carries beside a sample's payload. Wall stamps are
 * CLOCK_MONOTONIC ns (docs/architecture.md, "Real time"). */
struct ives_lab_meta {
    int64_t wall_ns;       /* when the sample was produced; put: 0 = now */
    int64_t ref_wall_ns;   /* control: wall_ns of the plant state it was computed from; else -1 */
    int64_t ref_t_ns;      /* control: t_ns of that state; else -1 */
    int64_t tau_real_ns;   /* plant_state: the loop delay of the command applied over the step
                              that ended at its stamp; -1: none */
    int64_t act_latency_ns; /* plant_state: of that delay, the command's application minus its own
                              wall_ns; -1: none */
    int64_t arrival_ns;    /* get: when it reached this process */
    int64_t release_ns;    /* get: when it was handed over (after any injected delay) */
};

/*
 * The sample of topic t for run run_index stamped exactly t_ns, in its
 * in-memory struct (valid until the next call for the same topic). Samples
 * stamped earlier are dropped, later ones kept for later calls; requests for
 * one topic must not go back in (run_index, t_ns). Waits as long as the
 * publisher is alive and the timeout allows. With allow_missing, a gap in the
 * stamps (a lost sample) returns IVES_RC_MISSING instead of failing.
 */
ives_return_t ives_lab_get(struct ives_lab *l, enum ives_topic t, uint32_t run_index, int64_t t_ns,
                 bool allow_missing, const void **sample, struct ives_lab_meta *meta, struct ives_err *err);

/* Publishes sample (in-memory struct of topic t) for run_index, stamped by
 * the struct's own t_ns; fills in run id, sequence number, scenario hash and
 * the wall stamps of meta (NULL: produced now, no reference). */
ives_return_t ives_lab_put(struct ives_lab *l, enum ives_topic t, uint32_t run_index, const void *sample,
                 const struct ives_lab_meta *meta, struct ives_err *err);

/* The recorder's copies (idl/ives.idl, docs/topics.md): how many samples of
 * each of this service's outputs one batch gathers, recorder.batch_steps
 * base steps of them (1 to BATCH_MAX); called once, after ives_lab_open. */
int ives_lab_copy_batches(struct ives_lab *l, const struct ives_scenario *s, struct ives_err *err);
/* Writes what the batches of the copies hold: at the end of every run, so
 * that the recorder has every sample of it. */
ives_return_t ives_lab_flush(struct ives_lab *l, struct ives_err *err);

/* ------------------------------------------------------------------------
 * Real time (run.mode = realtime; docs/architecture.md, "Real time").
 * After the handshake a receive thread takes every sample as it arrives,
 * stamps its arrival, holds it for the latency the scenario injects on its
 * link (ives_latency.h), and then hands it over as the topic's newest
 * sample. A service reads the newest sample when its period comes; it never
 * waits for one. Counts and histograms go into the run's statistics.
 */
struct ives_scenario;
struct ives_hist;
struct ives_pace;

struct ives_realtime_params;
/* Asks for the scheduling of [realtime] (SCHED_FIFO, memory locking, a
 * 1 us timer slack) for the calling thread: call it before ives_lab_open,
 * so that the threads made after it (the receive thread, and Cyclone's when
 * its participant is the process's first) inherit it. What was obtained,
 * granted or refused, is written in words into buf (len bytes). */
void ives_lab_rt_schedule(const struct ives_realtime_params *p, char *buf, size_t len);
/* Starts real-time reception (after the handshake); sched: what
 * ives_lab_rt_schedule obtained, for the run statistics. */
int ives_lab_rt_start(struct ives_lab *l, const struct ives_scenario *s, const char *sched, struct ives_err *err);
/* A new run: the run's counters start from zero, injection is seeded for
 * it, and the control link's delay gains extra_control_ms (the run's tau). */
ives_return_t ives_lab_rt_run_begin(struct ives_lab *l, uint32_t run, double extra_control_ms, struct ives_err *err);
/* The sample of topic t stamped 0 in run, waiting for it (the start of a
 * run is exchanged as in lockstep, without injection); IVES_RC_NONE when
 * its producer is lost (ives_lab_rt_lost). */
ives_return_t ives_lab_rt_first(struct ives_lab *l, enum ives_topic t, uint32_t run, const void **sample,
                      struct ives_lab_meta *meta, struct ives_err *err);
/* The newest sample of topic t in run handed over so far (valid until the
 * next call for t; once the next run's samples arrive, the last one of run),
 * or IVES_RC_NONE when none of run has come. *stale (may be NULL) tells whether it
 * is older, at simulation time t_now_ns, than the staleness bound of its
 * link (a command's age from the state it was computed from); a stale use
 * is counted, and logged once per episode. On a physics link, a stale
 * stretch of more than realtime.max_stale_periods consecutive periods of
 * its producer is a physics outage, logged and counted in the run's
 * statistics, dated from the instant the input went stale. */
ives_return_t ives_lab_rt_latest(struct ives_lab *l, enum ives_topic t, uint32_t run, int64_t t_now_ns,
                       const void **sample, struct ives_lab_meta *meta, bool *stale, struct ives_err *err);
/* The start barrier of a run: announces SERVICE_ARMED and waits for the
 * plant's SERVICE_START; the plant waits for every other service's ARMED,
 * then chooses the common start (now + realtime.start_lead_ms) and
 * announces it. *t0_ns: the start, CLOCK_MONOTONIC. */
ives_return_t ives_lab_rt_arm(struct ives_lab *l, uint32_t run, int64_t *t0_ns, struct ives_err *err);
/* Peers' status, the receive thread's errors and signals, without waiting:
 * 0, -1 (err) or IVES_RC_STOPPED. A producer whose writer has not been
 * alive for the liveliness grace fails it, except the controller's: in real
 * time the lab survives its loss (the plant runs passive), and it is then
 * taken for lost, once, for the rest of the lab run. */
ives_return_t ives_lab_rt_check(struct ives_lab *l, struct ives_err *err);
/* Whether service s was taken for lost (only the controller can be): the
 * start barrier and the recorder no longer wait for it, and the plant's
 * first control sample of a run (ives_lab_rt_first) is IVES_RC_NONE. */
bool ives_lab_rt_lost(const struct ives_lab *l, enum ives_service s);
/* What ives_lab_rt_latest would hand over now, without taking it or counting
 * it as a use: its stamps (meta: release_ns, when it was handed over), its
 * own stamp, and whether it is stale at t_now_ns (a command's age runs from
 * the state it was computed from). 0, or IVES_RC_NONE when none of run has
 * come. */
ives_return_t ives_lab_rt_peek(struct ives_lab *l, enum ives_topic t, uint32_t run, int64_t t_now_ns,
                     struct ives_lab_meta *meta, int64_t *stamp_ns, bool *stale, struct ives_err *err);
/* The physics outages this service's inputs had in the current run so far,
 * the one going on included (called from the thread that reads them). */
uint32_t ives_lab_rt_outages(const struct ives_lab *l);
/* Those outages in words into buf ("ives_srm_block (srm -> plant) stale
 * from t = 2.856 s, still", the longest or the current of each input), and
 * how many inputs had one. */
int ives_lab_rt_outage_text(const struct ives_lab *l, char *buf, size_t len);
/* Sends the run's statistics (pacing from pace, the plant's tau, may be NULL). */
ives_return_t ives_lab_rt_run_end(struct ives_lab *l, uint32_t run, const struct ives_pace *pace,
                        const struct ives_hist *tau, const struct ives_hist *tau_sched, struct ives_err *err);

/* One service's statistics of a run, as the recorder receives them. */
struct ives_lab_input_stats {
    bool present;
    uint64_t received, lost, injected_lost, stale, reordered;
    uint32_t outages;                  /* physics outages (a physics link only) */
    int64_t outage_start_ns, outage_ns; /* the longest: its start (-1: none) and length, simulation time */
    int64_t outage_total_ns;           /* all of them */
    struct ives_hist *arrival, *release;
};
/* A service's clock against the lab's (docs/deploying.md, "Clocks"). */
struct ives_lab_clock {
    bool known;                   /* estimated (the plant: its clock is the lab's) */
    bool reference;               /* the plant */
    int64_t offset_ns;            /* its host's clock minus the plant's, as applied */
    int64_t uncertainty_ns;       /* the estimate's error bound */
    uint32_t probes;              /* estimates during the run */
    int64_t drift_ns;             /* their largest distance from the applied one */
};
/* This process's clock, now (real time; zeros in lockstep). */
void ives_lab_rt_clock(struct ives_lab *l, struct ives_lab_clock *out);

struct ives_lab_run_stats {
    enum ives_service service;
    uint32_t run_index;
    uint64_t slots, misses, skipped, published;
    int64_t overrun_max_ns, overrun_total_ns;
    struct ives_lab_clock clock;
    struct ives_hist *wake, *tau, *tau_sched;
    char sched[96];
    struct ives_lab_input_stats in[IVES_NTOPICS];
};

/* What the recorder's pump returns. */
enum ives_lab_event_kind { IVES_LAB_EV_NONE, IVES_LAB_EV_SAMPLE, IVES_LAB_EV_STATS };
struct ives_lab_event {
    enum ives_lab_event_kind kind;
    enum ives_topic topic;        /* SAMPLE */
    uint32_t run_index;
    int64_t t_ns;
    uint64_t seq;
    const void *sample;           /* SAMPLE: its in-memory struct, valid until the next call */
    struct ives_lab_meta meta;    /* SAMPLE */
    struct ives_lab_run_stats *stats; /* STATS: valid until the next call */
};
/* The recorder in real time: the next sample or statistics to arrive, in
 * arrival order, waiting until until_ns at most (IVES_LAB_EV_NONE then).
 * Returns 0, -1 (err) or IVES_RC_STOPPED. */
ives_return_t ives_lab_rt_next(struct ives_lab *l, int64_t until_ns, struct ives_lab_event *ev, struct ives_err *err);

/* The observers the start waited for (--observers), in words ("participant
 * GUID on host H (pid P): topics; ..."), and how many. */
int ives_lab_observers_text(const struct ives_lab *l, char *buf, size_t size);

/* Per-topic reception counts of this process, from the sequence numbers of
 * its pinned writer: lost = numbers skipped, late = numbers at or below one
 * already seen; and the samples of foreign writers it dropped. */
struct ives_lab_counts {
    uint64_t received;
    uint64_t lost;
    uint64_t late;
    uint64_t foreign;   /* dropped: from a writer not of the topic's pinned publisher */
    uint64_t foreign_writers; /* met: writers not of the topic's pinned publisher (the recorder:
                                 on the topic itself, which it does not read, and on its copy) */
};
void ives_lab_counts(struct ives_lab *l, enum ives_topic t, struct ives_lab_counts *c);
/* Statuses and run statistics ignored because a foreign writer sent them
 * (a forged FAILED, DONE or STOPPED, ...). */
uint64_t ives_lab_forged_statuses(struct ives_lab *l);
/* The foreign writers this process's readers have met on any topic, whether
 * they sent anything or not (the ones matched now are sorted first). */
uint64_t ives_lab_foreign_writers(struct ives_lab *l);
/* Why a run's results cannot be trusted, in why ("" when they can), from
 * the counts of its n topics, its forged statuses and the foreign writers
 * met: a foreign writer was there (in either mode: even a silent one can
 * make a live publisher look dead), or, in lockstep, where every sample
 * arrives once and in order, a sample was lost or came late. */
void ives_lab_distrust(const struct ives_lab_counts *k, int n, uint64_t forged, uint64_t foreign_writers,
                       bool realtime, char *why, size_t size);

/* How a service ends, as it tells the others. */
enum ives_lab_end { IVES_LAB_END_DONE, IVES_LAB_END_FAILED, IVES_LAB_END_STOPPED };

/* Announces the end (for FAILED, failure: its message, and the peer it is
 * owed to, which the others pass on) and deletes the participant, which
 * frees every DDS entity; l may be NULL. */
void ives_lab_close(struct ives_lab *l, enum ives_lab_end end, const struct ives_err *failure);

#endif
