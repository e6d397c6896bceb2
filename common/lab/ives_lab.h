/*
 * ives_lab: what every lab service shares over Cyclone DDS.
 *
 *  - One table of the topics (name, IDL type, publisher, subscribers) and one
 *    of the services (inputs, outputs, period), in ives_lab.c: the only place
 *    that says who talks to whom (docs/topics.md prints the same table).
 *  - The DDS entities and their QoS: one participant per process, in the run's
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
};

/* Parses the options shared by every lab executable at argv[*i]: --run-id,
 * --domain, --timeout. Returns 1 if argv[*i] was one (and advances *i), 0 if
 * not, -1 on a bad value (err says why). */
int ives_lab_parse_opt(struct ives_lab_opts *o, int argc, char **argv, int *i, struct ives_err *err);
void ives_lab_opts_default(struct ives_lab_opts *o);
/* The usage lines of those options. */
extern const char ives_lab_opts_usage[];

const char *ives_topic_name(enum ives_topic t);
const char *ives_service_name(enum ives_service s);
/* The service that publishes topic t. */
enum ives_service ives_topic_publisher(enum ives_topic t);
/* Whether service s reads / writes topic t. */
bool ives_service_reads(enum ives_service s, enum ives_topic t);
bool ives_service_writes(enum ives_service s, enum ives_topic t);

struct ives_scenario;
/* A service's period in base steps (1 for the plant, 0 for the recorder,
 * which has none), and the scenario key that sets it (NULL: none). */
int ives_service_period_steps(const struct ives_scenario *s, enum ives_service svc);
const char *ives_service_period_key(enum ives_service svc);

struct ives_lab;

/* Signals first: blocks SIGINT and SIGTERM in every thread (call before any
 * other thread exists) and starts the thread that waits for them. */
int ives_lab_signals_init(struct ives_err *err);

/* Creates the participant, topics, readers and writers of service self. */
int ives_lab_open(struct ives_lab **out, enum ives_service self, const struct ives_lab_opts *o,
                  uint64_t scenario_hash, struct ives_err *err);

/* Writes the one start line: service, run, domain, rate, inputs, outputs. */
void ives_lab_log_start(const struct ives_lab *l, FILE *out, const char *rate);

/*
 * The start handshake (docs/architecture.md): waits until every writer has
 * matched the readers of every subscribing service and every reader its
 * writer, announces READY, then waits for READY from every other service.
 */
int ives_lab_handshake(struct ives_lab *l, struct ives_err *err);

/* Return codes of ives_lab_get besides 0 and -1. */
#define IVES_LAB_STOPPED 1   /* a signal arrived: stop cleanly */
#define IVES_LAB_MISSING 2   /* (allow_missing) the sample was lost: a later one came */

/*
 * The sample of topic t for run run_index stamped exactly t_ns, in its
 * in-memory struct (valid until the next call for the same topic). Samples
 * stamped earlier are dropped, later ones kept for later calls; requests for
 * one topic must not go back in (run_index, t_ns). Waits as long as the
 * publisher is alive and the timeout allows. With allow_missing, a gap in the
 * stamps (a lost sample) returns IVES_LAB_MISSING instead of failing.
 */
int ives_lab_get(struct ives_lab *l, enum ives_topic t, uint32_t run_index, int64_t t_ns,
                 bool allow_missing, const void **sample, struct ives_err *err);

/* Publishes sample (in-memory struct of topic t) for run_index, stamped by
 * the struct's own t_ns; fills in run id, sequence number and scenario hash. */
int ives_lab_put(struct ives_lab *l, enum ives_topic t, uint32_t run_index, const void *sample,
                 struct ives_err *err);

/* Per-topic reception counts of this process, from the sequence numbers:
 * lost = numbers skipped, late = numbers at or below one already seen. */
struct ives_lab_counts {
    uint64_t received;
    uint64_t lost;
    uint64_t late;
};
void ives_lab_counts(const struct ives_lab *l, enum ives_topic t, struct ives_lab_counts *c);

/* How a service ends, as it tells the others. */
enum ives_lab_end { IVES_LAB_END_DONE, IVES_LAB_END_FAILED, IVES_LAB_END_STOPPED };

/* Announces the end (with the error message for FAILED) and deletes the
 * participant, which frees every DDS entity; l may be NULL. */
void ives_lab_close(struct ives_lab *l, enum ives_lab_end end, const char *message);

#endif
