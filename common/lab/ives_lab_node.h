/*
 * ives_lab_node: the inside of one lab process's DDS node, shared by the
 * lab's own modules (ives_lab.c: entities, status, handshake, lockstep;
 * ives_rt.c: real-time reception, injection, start barrier, run
 * statistics). Internal to common/lab: nothing outside includes it.
 */
#ifndef IVES_LAB_NODE_H
#define IVES_LAB_NODE_H

#include <pthread.h>
#include <stdbool.h>
#include <stdint.h>

#include "dds/dds.h"
#include "ives.h"
#include "ives_lab.h"
#include "ives_lab_qos.h"
#include "ives_seq.h"

/* Liveliness lease of every writer. A writer that is not alive for
 * LAB_DEAD_NS in a row is taken for dead: a process that was killed is then
 * noticed within about LAB_DEAD_NS + LAB_LEASE_NS, while a pause of a few
 * seconds (a loaded machine, a debugger) is survived. A writer that is gone
 * (deleted, or its participant's lease expired) fails at once. */
#define LAB_LEASE_NS DDS_SECS(1)
#define LAB_DEAD_NS DDS_SECS(5)
/* Longest time a write may block on a full writer history. */
#define LAB_MAX_BLOCKING_NS DDS_SECS(10)
/* Poll period of the waits: liveliness, peers' status, timeouts. */
#define LAB_TICK_NS DDS_MSECS(50)

/* Real time: the history of a data reader and writer, in samples; the
 * recorder's, which must keep every sample while it writes its files. */
#define LAB_RT_DEPTH 64
#define LAB_RT_RECORDER_DEPTH 8192

/* How a service that stops because of a peer begins its message. */
#define LAB_STOPPING "stopping: "

#define BIT(t) (1u << (t))
#define ALL_TOPICS (BIT(IVES_NTOPICS) - 1u)

#define DDS_CHECK(call, what)                                                                   \
    do {                                                                                        \
        dds_return_t rc_ = (call);                                                              \
        if (rc_ < 0)                                                                            \
            return ives_err_set(err, "%s: %s", what, dds_strretcode(rc_));                     \
    } while (0)

struct lab_item {
    uint32_t run_index;
    int64_t t_ns;
    struct ives_lab_meta meta;
    void *mem;
};

/* Free in-memory samples of one topic, for reuse. */
struct lab_pool {
    void **free;
    size_t len, cap;
};
/* A sample of size bytes: a free one, or a new one (NULL when out of memory). */
void *lab_pool_get(struct lab_pool *p, size_t size);
/* Gives mem back (freed at once when the pool cannot grow); NULL is ignored. */
void lab_pool_put(struct lab_pool *p, void *mem);
void lab_pool_free(struct lab_pool *p);

/* Pinned writers (ives_lab_pin.c): the writers a reader has met, each
 * believed or foreign, the foreign ones met and the samples of foreign ones
 * it dropped. Writers no longer matched make room when the cache is full;
 * beyond LAB_PIN_WRITERS matched at once, foreign writers are judged on
 * each sample and logged once for all. */
#define LAB_PIN_WRITERS 16
#define LAB_GUID_STR 40
struct lab_writer_seen {
    dds_instance_handle_t handle;
    bool foreign;
    bool logged;
    bool status_logged;   /* ives_status: its first forged status logged (it may have been logged as matched first) */
    bool lab;             /* status and statistics: a writer of one of the lab's participants, ... */
    dds_guid_t participant; /* ... this one, kept for when it is no longer matched */
};
struct lab_pin_cache {
    struct lab_writer_seen w[LAB_PIN_WRITERS];
    int n;
    bool overflow_logged;
    uint64_t foreign;          /* samples (statuses) dropped */
    uint64_t foreign_writers;  /* foreign writers met, whether they sent or not */
};
/* A peer service, pinned at the handshake to the participant whose status
 * first spoke for it. */
struct lab_peer_pin {
    bool pinned;
    dds_guid_t guid;
    char guid_str[LAB_GUID_STR];
    dds_instance_handle_t status_writer;
    int pid;                 /* its participant's __Pid, else what its status said */
    char host[64];
};

struct lab_input {
    dds_entity_t reader, readcond, waitset;
    struct lab_item *q;    /* lockstep: samples not yet asked for, in arrival order */
    size_t q_len, q_cap;
    struct lab_pool pool;
    struct ives_seq seq;   /* from 0: lockstep sees every sample of its writer */
    struct ives_lab_counts counts;
    struct lab_pin_cache pins;
    /* its matched writers, the publisher's and foreign ones, as last sorted
     * (lab_writer_state: again only when the matched set changed) */
    bool writers_sorted;
    int writers_ours, writers_foreign;
    /* the recorder: reader takes the topic's copy, in batches; the batch
     * being read, its samples handed out one at a time (lab_take_copy) */
    bool copies;
    void *copy_loan;
    uint32_t copy_len, copy_next;
    int64_t copy_arrival_ns;
};

struct lab_output {
    dds_entity_t writer;
    uint64_t seq;
    void *idl;             /* the sample being written */
    void *scratch;         /* its sequence buffers */
    /* the recorder's copy (idl/ives.idl): its writer, the batch being
     * gathered (copy_len of at most copy_max samples, each with sequence
     * buffers of its own, made when first used) */
    dds_entity_t copy_writer;
    int copy_max, copy_len;
    char *copy_samples;
    void **copy_scratch;
};

/* The recorder's watch over the data topics it reads only as copies
 * (ives_lab_pin.c): every writer discovered on them in the lab's partition
 * (DCPSPublication), judged once the peers are pinned. */
#define LAB_WATCH_MAX 64
/* The most observers (--observers) a lab waits for. */
#define LAB_OBSERVERS_MAX 16
struct lab_watch {
    dds_entity_t reader;                   /* DCPSPublication, with a listener */
    int n;
    bool overflow, overflow_logged;        /* more writers than it can hold: counted as one foreign */
    struct {
        dds_guid_t writer, participant;
        int topic;
        bool judged, foreign;
    } w[LAB_WATCH_MAX];
};

struct lab_rt;             /* real-time reception (ives_rt.c) */

struct ives_lab {
    enum ives_service self;
    dds_guid_t self_guid;                  /* its participant's: its own status writer is no peer's */
    struct ives_lab_opts o;
    uint64_t hash;
    bool realtime;                         /* run.mode = realtime: the QoS and reception differ */
    dds_entity_t participant, publisher, subscriber, guard;
    dds_entity_t status_topic, status_writer, status_reader, status_readcond, status_waitset;
    uint64_t status_seq;
    int peer_state[IVES_NSERVICES];        /* ives_ServiceState, -1 unknown */
    char peer_message[IVES_NSERVICES][256];
    int peer_culprit[IVES_NSERVICES];   /* a FAILED peer's culprit (its status), -1: its own */
    int peer_pid[IVES_NSERVICES];
    uint32_t peer_run[IVES_NSERVICES];     /* the run_index of its last status */
    int64_t peer_start_ns[IVES_NSERVICES]; /* its last status's start_ns */
    struct lab_input in[IVES_NTOPICS];
    struct lab_output out[IVES_NTOPICS];
    dds_entity_t stats_topic, stats_writer, stats_reader; /* real time: RunStats */
    dds_entity_t clock_writer, clock_reader; /* real time: ClockProbe (the plant: answers, the others: questions) */
    uint64_t stats_seq;
    uint32_t run_index;                    /* progress, reported in the status */
    int64_t t_ns;
    struct lab_rt *rt;
    const struct lab_rt_ops *rt_ops;   /* set with rt by ives_lab_rt_start; NULL in lockstep */
    struct lab_peer_pin peer_pin[IVES_NSERVICES];
    bool handshake_done;                   /* pins are set: no new peer is believed */
    struct lab_pin_cache status_pins, stats_pins;
    dds_entity_t pp_reader;                /* DCPSParticipant, for a foreign writer's host (lazily) */
    pthread_mutex_t pin_lock;              /* the pins: the receive thread judges, the main thread looks */
    struct lab_watch watch;                /* under pin_lock */
    dds_entity_t observer_reader;          /* --observers: DCPSSubscription */
    int n_observers;                       /* the observers met at the handshake */
    struct lab_observer {
        dds_guid_t participant;
        unsigned topics;                   /* bit per enum ives_topic */
        char host[64];
        int pid;
    } observers[LAB_OBSERVERS_MAX];
};

/* The service table's name of s. */
const char *lab_service_name(enum ives_service s);
/* How many services read topic t itself, and how many its copy in batches
 * (the recorder: idl/ives.idl, "The recorder's copies"), when the services
 * of the mask external (bit per enum ives_service, --external) are not the
 * lab's own: a service outside the lab writes its topic only, and the
 * recorder reads that topic itself. Whether service s reads copies at all,
 * and whether it reads input t's copy. */
int lab_readers_of(unsigned external, enum ives_topic t);
int lab_copy_readers_of(unsigned external, enum ives_topic t);
bool lab_reads_copies(enum ives_service s);
bool lab_reads_copy(unsigned external, enum ives_service s, enum ives_topic t);
/* The name of the topic that service s reads for input t: the topic's, or
 * its copy's. */
const char *lab_input_topic_name(unsigned external, enum ives_service s, enum ives_topic t);
/* The control topics' names, and whether a service writes run statistics
 * (ives_lab_table.c). */
extern const char lab_status_topic[], lab_stats_topic[], lab_clock_topic[], lab_clock_answer_topic[];
/* Real time: the clock probe's topic, writer and reader (ives_rt_clock.c). */
int lab_clock_create(struct ives_lab *l, struct ives_err *err);
/* Whether the writer behind handle h, matched by reader, is of service s's
 * pinned participant (ives_lab_pin.c). */
bool lab_pin_writer_is(struct ives_lab *l, dds_entity_t reader, dds_instance_handle_t h, enum ives_service s);
bool lab_writes_stats(enum ives_service s);
/* True once SIGINT or SIGTERM arrived (or the process is stopping:
 * ives_lab_stop_process); and whether it arrives within 0.1 s. */
bool lab_signalled(void);
/* The guard condition of one of the process's services, triggered on a
 * signal (ives_lab_signals.c); unregistered before it is deleted. */
void lab_guard_register(dds_entity_t gc);
void lab_guard_unregister(dds_entity_t gc);
/* Owes the failure in err to peer culprit (err->culprit, the exit status
 * 10 + culprit of ives_service.h); returns -1. */
int lab_blame(struct ives_err *err, enum ives_service culprit);

bool lab_signal_follows(void);
/* Publishes this service's status; start_ns for SERVICE_START, else 0;
 * culprit: for SERVICE_FAILED, the service it owes the failure to, -1: its own. */
int lab_status_put(struct ives_lab *l, ives_ServiceState state, int64_t start_ns, const char *message,
                   int culprit, struct ives_err *err);
/* Takes every status sample that arrived; fails when a peer failed or stopped. */
ives_return_t lab_poll_status(struct ives_lab *l, struct ives_err *err);
/* Whether topic t's writer is still matched, and whether it is alive. */
int lab_writer_state(struct ives_lab *l, enum ives_topic t, bool *matched, bool *alive, struct ives_err *err);
/* Whether foreign writers are matched beside topic t's own, so that its
 * publisher, matched but not alive, may only look dead; and then the error
 * that says so (-1), which blames no peer. */
bool lab_publisher_hidden(const struct ives_lab *l, enum ives_topic t);
int lab_hidden_publisher_err(const struct ives_lab *l, enum ives_topic t, struct ives_err *err);
/* The lab's header of an arrived sample. */
struct lab_header {
    uint32_t run_index;
    int64_t t_ns;
    uint64_t seq;
    struct ives_lab_meta meta;   /* wall stamps; arrival_ns and release_ns: when it was taken */
};
/* Takes the next sample of this lab's run from reader (topic t's, or its
 * run statistics' with t = IVES_NTOPICS): IVES_RC_OK with the loan in
 * *loan, to be given back with dds_return_loan(reader, loan, 1), and its
 * header; IVES_RC_NONE when none is waiting. Invalid samples and samples of
 * another run sharing the partition are given back and skipped; one of
 * another scenario is an error naming its publisher. */
ives_return_t lab_take(struct ives_lab *l, dds_entity_t reader, enum ives_topic t, void **loan,
                       struct lab_header *h, struct ives_err *err);
/* The recorder's lab_take on input t (in->copies): the next sample of this
 * lab's run out of the batches of its copy, as lab_take hands out one, and
 * with the same checks, but no loan to give back: the batch's is given
 * back once its samples are handed out (the sample stays valid until the
 * next call for t); its arrival is its batch's. */
ives_return_t lab_take_copy(struct ives_lab *l, enum ives_topic t, const void **idl, struct lab_header *h,
                            struct ives_err *err);
/* Frees the batch of an output's copy (ives_lab_copy_batches). */
void lab_copy_free(struct lab_output *o);
/* Gives back the batch that lab_take_copy holds on input t, if any. */
void lab_copy_release(struct ives_lab *l, enum ives_topic t);
/* Counts a sample's sequence number on its input: received, and late
 * (not after the last seen) or the gap before it as lost. */
void lab_count_seq(struct lab_input *in, uint64_t seq);

/* Pinned writers, ives_lab_pin.c. Whether the writer behind handle h (as
 * reader matched it) belongs to service s's pinned participant: 1, or 0
 * when it is foreign (counted in c, logged once with its GUID and host;
 * what names the sample in that line). */
int lab_pin_writer(struct ives_lab *l, dds_entity_t reader, struct lab_pin_cache *c, int s,
                   dds_instance_handle_t h, const char *what);
/* How many of reader's matched writers are service s's; *foreign: the
 * others (a new one is counted and logged as lab_pin_writer does; what
 * names its topic). */
int lab_pin_matched_count(struct ives_lab *l, dds_entity_t reader, struct lab_pin_cache *c, int s,
                          const char *what, int *foreign);
/* Whether a status claiming to be service s (from handle h, declaring
 * claimed_pid) is believed: before the handshake its participant is pinned;
 * after it, or from a process lying about its pid, it is ignored, counted
 * and logged once (0). Two honest claimants of one service before the
 * handshake are an error (-1). */
int lab_pin_status(struct ives_lab *l, int s, dds_instance_handle_t h, int claimed_pid, int state,
                   struct ives_err *err);
/* Helpers of the pins, for the observers (ives_lab_observers.c): a GUID in
 * the form the logs give; a participant's host and pid as it announced
 * them ("unknown", -1); whether participant g is this process's or a
 * pinned peer's; whether partition QoS q names the lab run's partition. */
void lab_pin_guid_str(const dds_guid_t *g, char out[LAB_GUID_STR]);
void lab_pin_participant_info(struct ives_lab *l, const dds_guid_t *guid, char *host, size_t host_size, int *pid);
bool lab_pin_of_lab(const struct ives_lab *l, const dds_guid_t *g);
bool lab_pin_in_partition(const struct ives_lab *l, const dds_qos_t *q);
/* --observers N (ives_lab_observers.c): the start handshake's last
 * condition, whether N participants outside the lab have readers on the
 * data topics and this process's writers have matched every one of those
 * readers on their topics (else what is missing, appended to missing at
 * *len); the observers kept when it holds. 0, or -1. */
int lab_observers_ready(struct ives_lab *l, bool *ready, char *missing, size_t size, size_t *len,
                        struct ives_err *err);
/* The recorder: starts watching the writers of the topics it reads as
 * copies (a listener on DCPSPublication). 0, or -1. */
int lab_pin_watch_start(struct ives_lab *l, struct ives_err *err);
/* The foreign writers the watch found on topic t (0 elsewhere). */
uint64_t lab_pin_watch_foreign(struct ives_lab *l, enum ives_topic t);
/* The end of the handshake: no new peer is believed from now on, and the
 * matched writers of the inputs, the status and the run statistics are
 * sorted. 0, or -1. */
int lab_pin_handshake_done(struct ives_lab *l, struct ives_err *err);
/* After the handshake: sorts the writers matched on the status and
 * run-statistics readers (changed_only: on a reader whose matched set
 * changed since the last look). One of a participant that is neither this
 * process's nor a pinned peer's is foreign: counted as met and logged once,
 * whether it sent anything or not, as the data readers' are. 0, or -1. */
int lab_pin_sort_lab_writers(struct ives_lab *l, bool changed_only, struct ives_err *err);
/* How many of writer's matched readers belong to this process or to a
 * pinned peer (a foreign reader is matched as any is); or a DDS error. */
int lab_pin_lab_readers(struct ives_lab *l, dds_entity_t writer);
/* c's count of dropped samples, read under the lock. */
uint64_t lab_pin_foreign(struct ives_lab *l, const struct lab_pin_cache *c);

/* The teardown of real-time reception (ives_rt.c), which the lab's core
 * calls through l->rt_ops without depending on it: stop the receive
 * thread (before the participant goes), and free what it held. */
struct lab_rt_ops {
    void (*stop)(struct ives_lab *l);
    void (*free)(struct ives_lab *l);
};

#endif
