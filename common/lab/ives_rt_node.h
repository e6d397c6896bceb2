/*
 * ives_rt_node: the inside of the lab's real time, shared by its files and
 * internal to them (ives_rt.c: reception, injection, setup and runs;
 * ives_rt_read.c: reading; ives_rt_barrier.c: liveliness and the start
 * barrier; ives_rt_stats.c: run statistics and the recorder's pump).
 * Units: ns on CLOCK_MONOTONIC, ms in the scenario.
 */
#ifndef IVES_RT_NODE_H
#define IVES_RT_NODE_H

#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>

#include "dds/dds.h"
#include "ives_hist.h"
#include "ives_latency.h"
#include "ives_lab_node.h"
#include "ives_rng.h"
#include "ives_scenario.h"
#include "ives_seq.h"

/* Samples held for their injected delay, per link, at most: beyond, the
 * oldest held sample is dropped and counted as lost. */
#define RT_PENDING_MAX 4096
/* Physics outages logged per input and run; later ones are counted only. */
#define RT_OUTAGES_LOGGED 10
/* Status, liveliness and receive errors are looked at this often while running. */
#define RT_CHECK_NS DDS_MSECS(20)

/* Whether the lab survives the loss of topic t's producer in real time: the
 * controller's (the plant then runs passive). */
static inline bool rt_survivable(enum ives_topic t)
{
    return t == IVES_T_CONTROL;
}

struct rt_held {
    int64_t release_ns;
    int64_t inject_ns;               /* the delay injected on it */
    uint32_t run_index;
    int64_t t_ns;
    uint64_t seq;
    struct ives_lab_meta meta;
    void *mem;
};

struct rt_input {
    bool active;                     /* this process reads the topic (and is not the recorder) */
    struct ives_link_latency lat;    /* injected on this link */
    double extra_ms;                 /* the run's tau, on the control link */
    int64_t period_bound_ns;         /* realtime.stale_periods of the producer's period */
    bool physics;                    /* a coupling inside the car: its staleness is a physics outage */
    int64_t outage_bound_ns;         /* realtime.max_stale_periods of the producer's period: stale
                                        for longer is a physics outage */
    struct ives_rng rng;
    /* the receive thread's own */
    struct rt_held *held;            /* sorted by release time */
    size_t n_held, cap_held;
    struct lab_pool pool;
    struct ives_seq seq;             /* from the first number seen: a run's start sample went the lockstep way */
    /* shared under lab_rt.lock */
    bool have;                       /* newest: a sample handed over */
    struct rt_held newest;
    uint64_t received, lost, injected_lost, stale, reordered;
    struct ives_hist arrival, release;
    bool stale_episode;              /* in a stale episode: logged at its start */
    /* physics outages of the run (the reading thread's, read at the run's end under the lock) */
    bool in_outage;
    int64_t outage_from_ns;          /* simulation time the current one began */
    int64_t last_use_ns;             /* simulation time of the last use */
    uint32_t outages;
    int64_t outage_start_ns, outage_ns, outage_total_ns; /* the longest: its start and length; all */
    /* the service's copy */
    void *copy;
    uint64_t copy_seq;
    bool copy_valid;
    struct ives_lab_meta copy_meta;
    int64_t copy_t_ns;
    int64_t copy_inject_ns;
};

/* A sample the recorder's listener took, waiting for its pump. */
struct rt_record {
    enum ives_topic topic;
    struct lab_header h;
    void *mem;                       /* from rt->in[topic].pool */
};

/* What an input's on_data_available listener is given. */
struct rt_listen {
    struct ives_lab *l;
    enum ives_topic t;
};

/* The clock exchange with the plant (ives_rt_clock.c), under lab_rt's lock. */
struct rt_clock {
    bool listening, cond_made;
    pthread_cond_t answered;         /* CLOCK_MONOTONIC: an awaited answer came */
    uint64_t seq;                    /* the next question's number */
    uint64_t waiting_seq;            /* the question an estimate waits on (UINT64_MAX: none) */
    int64_t waiting_t1;
    bool got;
    int64_t got_theta, got_delta;
    uint64_t periodic_seq;           /* the latest periodic question (UINT64_MAX: answered) */
    int64_t periodic_t1, last_probe_ns;
    bool known;                      /* an estimate applies (or this is the plant) */
    int64_t offset_ns;               /* host clock minus the plant's */
    int64_t uncertainty_ns;          /* half the kept answer's round trip */
    uint32_t probes;                 /* periodic answers this run */
    int64_t drift_ns;                /* their largest distance from offset_ns */
};

struct lab_rt {
    pthread_t thread;                /* the release thread: held samples, when due */
    bool thread_started;
    atomic_bool stop;
    pthread_mutex_t lock;
    pthread_cond_t handed;           /* a sample was handed over */
    pthread_cond_t held;             /* a sample was held (CLOCK_MONOTONIC), or stop */
    struct rt_listen listen[IVES_NTOPICS];
    /* held by whoever takes a topic's samples, for the whole take: Cyclone
     * may call a reader's listener from more than one thread, and the
     * samples must reach the sequence accounting in the order taken */
    pthread_mutex_t take_lock[IVES_NTOPICS];
    bool listening[IVES_NTOPICS];    /* the listener is set on l->in[t].reader */
    dds_entity_t waitset;            /* the recorder's pump */
    uint32_t run;
    struct rt_input in[IVES_NTOPICS];
    bool failed;                     /* the receive thread's first error, in err */
    struct ives_err err;
    const struct ives_scenario *s;   /* the service's, alive as long as the lab */
    char sched[96];
    int64_t last_check_ns;
    int64_t dead_since_ns[IVES_NTOPICS];     /* when an input's writer was last seen gone, 0: alive */
    bool lost[IVES_NSERVICES];               /* a producer whose loss is survived, taken for lost */
    uint64_t published_at_begin[IVES_NTOPICS];
    /* the recorder's pump (ives_rt_stats.c): the samples its listeners
     * took (ives_rt.c), in the order they arrived (rq[rq_head .. rq_n)),
     * under lock */
    struct rt_record *rq;
    size_t rq_head, rq_n, rq_cap;
    void *mem[IVES_NTOPICS];
    struct ives_lab_run_stats stats;
    struct ives_hist stats_hist[3 + 2 * IVES_NTOPICS];
    struct rt_clock clock;
};

/* The clock exchange (ives_rt_clock.c): its listener set (rt_clock_start),
 * removed (rt_clock_stop) and freed; an estimate at the start of each run,
 * applied to the process's clock (rt_clock_estimate; the plant: nothing);
 * a periodic estimate, at most once a second (rt_clock_tick). */
int rt_clock_start(struct ives_lab *l, struct ives_err *err);
void rt_clock_stop(struct ives_lab *l);
void rt_clock_free(struct ives_lab *l);
ives_return_t rt_clock_estimate(struct ives_lab *l, struct ives_err *err);
int rt_clock_tick(struct ives_lab *l, struct ives_err *err);

/* The end of a physics outage still open on in at the end of its run
 * (ives_rt_read.c), before its statistics are sent. */
void rt_physics_close(struct rt_input *in);

#endif
