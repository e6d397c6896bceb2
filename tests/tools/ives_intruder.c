/*
 * ives-intruder: a test tool that plays the extra program on the lab's host
 * of issue 11 (docs/security.md): it joins a lab's DDS domain and partition
 * and listens, publishes its own ives_control stamped ahead of the real
 * controller's, forges a service's status, or keeps an ives_control writer
 * that never writes and lets its liveliness lapse (so that a lab that
 * counted alive writers would take its live controller for dead), or an
 * ives_status or ives_run_stats writer that never writes (so that a lab
 * that counted only the statuses it took would miss it). It is no service: it takes
 * no scenario, and its security, if any, comes only from CYCLONEDDS_URI
 * (a participant without a certificate, or one holding a lab identity).
 *
 *   ives-intruder --domain N --partition RUN_ID --run-id RUN_ID [--seconds S]
 *                 [--listen] [--publish-control U_N [--nan] [--hash HEX]]
 *                 [--forge-status SERVICE:STATE] [--silent-control | --silent-status | --silent-stats]
 *
 * It stays S s (a forge alone: 1 s after it was written), or until SIGTERM
 * or SIGINT, which end it as S s would: a test can keep it listening for
 * exactly as long as a lab runs.
 *
 * Exit status: 0 done; 1 a DDS error; 2 a bad command line; 3 the control
 * writer, or a write, was refused; 4 nothing to act on within S s (no
 * ives_plant_state sample to copy, no status reader to forge to, no
 * reader matched by the silent writer).
 */
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "ives.h"
#include "ives_clock.h"
#include "ives_lab.h"
#include "ives_lab_qos.h"

#define INTRUDER_DDS 1
#define INTRUDER_USAGE 2
#define INTRUDER_REFUSED 3
#define INTRUDER_NOTHING 4

/* Its readers' history: deep enough for a lockstep run's bursts, and never
 * blocking the lab's writers (keep-last). */
#define INTRUDER_DEPTH 64
/* How far ahead of the plant state it copies a command is stamped. */
#define INTRUDER_AHEAD_NS 1000000

static volatile sig_atomic_t intruder_stop;

static void intruder_on_signal(int sig)
{
    (void)sig;
    intruder_stop = 1;
}

struct intruder_opts {
    int domain;
    const char *partition;
    const char *run_id;
    double seconds;
    bool listen;
    bool publish;
    double u_n;
    bool nan;
    bool have_hash;
    uint64_t hash;
    bool forge;
    bool silent;
    const char *silent_other;                 /* --silent-status, --silent-stats: its topic */
    char forge_service[16];
    ives_ServiceState forge_state;
};

struct intruder {
    struct intruder_opts o;
    dds_entity_t participant, publisher, subscriber, waitset;
    dds_entity_t plant_reader, control_reader, status_reader;
    dds_entity_t part_reader, pub_reader;     /* builtin: participants, writers */
    dds_entity_t control_writer, status_writer;
    dds_entity_t silent_writer;               /* --silent-status, --silent-stats */
    uint64_t n_plant, n_control, n_status;
    bool have_plant;                          /* a plant state of the run was seen */
    uint64_t plant_hash;
    uint64_t control_seq;
    bool forged;
    int silent_matched;                       /* most readers of others the silent writer matched */
};

static void intruder_usage(FILE *out)
{
    fprintf(out,
            "usage: ives-intruder --domain N --partition RUN_ID --run-id RUN_ID [--seconds S] MODE...\n"
            "  --listen                  subscribe to ives_plant_state, ives_control and ives_status;\n"
            "                            print what was discovered and received after S s\n"
            "  --publish-control U_N     write ives_control with u_n = U_N at every plant state seen,\n"
            "                            stamped 1 ms ahead, until S s pass\n"
            "      --nan                 u_n = NaN\n"
            "      --hash HEX            this scenario hash instead of the plant state's\n"
            "  --forge-status SERVICE:STATE  write one ives_status of SERVICE in STATE (FAILED, DONE,\n"
            "                            STOPPED), pid 4242, once a status reader matched\n"
            "  --silent-control          an ives_control writer with manual liveliness (lease 0.5 s)\n"
            "                            that never writes nor asserts it, until S s pass\n"
            "  --silent-status, --silent-stats  an ives_status (ives_run_stats) writer with the lab's QoS\n"
            "                            that never writes, until S s pass\n"
            "  --seconds S               how long it stays, s (default 5); SIGTERM or SIGINT end it\n"
            "                            as if S s had passed\n"
            "Security comes only from CYCLONEDDS_URI. Exit status: 0 done, 1 DDS error, 2 bad\n"
            "command line, 3 writer refused, 4 nothing to act on within S s.\n");
}

/* SERVICE:STATE of --forge-status; false when it is not one. */
static bool intruder_parse_forge(struct intruder_opts *o, const char *v)
{
    const char *colon = strchr(v, ':');
    if (!colon)
        return false;
    size_t n = (size_t)(colon - v);
    bool known = false;
    for (int s = 0; s < IVES_NSERVICES; s++) {
        const char *name = ives_service_name((enum ives_service)s);
        if (strlen(name) == n && strncmp(name, v, n) == 0)
            known = true;
    }
    if (!known || n >= sizeof o->forge_service)
        return false;
    memcpy(o->forge_service, v, n);
    o->forge_service[n] = '\0';
    const char *state = colon + 1;
    if (strcmp(state, "FAILED") == 0)
        o->forge_state = ives_SERVICE_FAILED;
    else if (strcmp(state, "DONE") == 0)
        o->forge_state = ives_SERVICE_DONE;
    else if (strcmp(state, "STOPPED") == 0)
        o->forge_state = ives_SERVICE_STOPPED;
    else
        return false;
    return true;
}

/* 0, or INTRUDER_USAGE with the reason printed. */
static int intruder_parse(struct intruder_opts *o, int argc, char **argv)
{
    memset(o, 0, sizeof *o);
    o->domain = -1;
    o->seconds = 5.0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            intruder_usage(stdout);
            return -1;
        }
        if (strcmp(a, "--listen") == 0) {
            o->listen = true;
            continue;
        }
        if (strcmp(a, "--silent-control") == 0) {
            o->silent = true;
            continue;
        }
        if (strcmp(a, "--silent-status") == 0 || strcmp(a, "--silent-stats") == 0) {
            if (o->silent_other) {
                fprintf(stderr, "ives-intruder: --silent-status and --silent-stats exclude each other\n");
                return INTRUDER_USAGE;
            }
            o->silent_other = strcmp(a, "--silent-status") == 0 ? "ives_status" : "ives_run_stats";
            continue;
        }
        if (strcmp(a, "--nan") == 0) {
            o->nan = true;
            continue;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, "ives-intruder: %s needs a value (or is unknown)\n", a);
            return INTRUDER_USAGE;
        }
        const char *v = argv[++i];
        char *end = NULL;
        if (strcmp(a, "--domain") == 0) {
            long d = strtol(v, &end, 10);
            if (!end || *end || end == v || d < 0 || d > 232) {
                fprintf(stderr, "ives-intruder: --domain %s: expected an integer from 0 to 232\n", v);
                return INTRUDER_USAGE;
            }
            o->domain = (int)d;
        } else if (strcmp(a, "--partition") == 0 || strcmp(a, "--run-id") == 0) {
            if (!*v || strlen(v) > 47) {
                fprintf(stderr, "ives-intruder: %s %s: expected 1 to 47 characters\n", a, v);
                return INTRUDER_USAGE;
            }
            *(strcmp(a, "--partition") == 0 ? &o->partition : &o->run_id) = v;
        } else if (strcmp(a, "--seconds") == 0) {
            o->seconds = strtod(v, &end);
            if (!end || *end || end == v || !(o->seconds > 0.0 && o->seconds <= 3600.0)) {
                fprintf(stderr, "ives-intruder: --seconds %s: expected seconds in (0, 3600]\n", v);
                return INTRUDER_USAGE;
            }
        } else if (strcmp(a, "--publish-control") == 0) {
            o->u_n = strtod(v, &end);
            if (!end || *end || end == v || !isfinite(o->u_n)) {
                fprintf(stderr, "ives-intruder: --publish-control %s: expected a force in N\n", v);
                return INTRUDER_USAGE;
            }
            o->publish = true;
        } else if (strcmp(a, "--hash") == 0) {
            unsigned long long h = strtoull(v, &end, 16);
            if (!end || *end || end == v || strlen(v) > 16) {
                fprintf(stderr, "ives-intruder: --hash %s: expected up to 16 hex digits\n", v);
                return INTRUDER_USAGE;
            }
            o->hash = (uint64_t)h;
            o->have_hash = true;
        } else if (strcmp(a, "--forge-status") == 0) {
            if (!intruder_parse_forge(o, v)) {
                fprintf(stderr, "ives-intruder: --forge-status %s: expected SERVICE:STATE, SERVICE one of the lab's "
                        "(road, srm, tire, controller, plant, recorder), STATE FAILED, DONE or STOPPED\n", v);
                return INTRUDER_USAGE;
            }
            o->forge = true;
        } else {
            fprintf(stderr, "ives-intruder: unknown option %s\n", a);
            return INTRUDER_USAGE;
        }
    }
    const char *missing = o->domain < 0 ? "--domain" : !o->partition ? "--partition" : !o->run_id ? "--run-id"
                          : !(o->listen || o->publish || o->forge || o->silent || o->silent_other)
                              ? "a mode (--listen, --publish-control, --forge-status, --silent-control, "
                                "--silent-status, --silent-stats)"
                          : NULL;
    if (o->publish && o->silent) {
        fprintf(stderr, "ives-intruder: --publish-control and --silent-control exclude each other\n");
        return INTRUDER_USAGE;
    }
    if (o->silent && o->silent_other) {
        fprintf(stderr, "ives-intruder: one silent writer at a time\n");
        return INTRUDER_USAGE;
    }
    if (!missing && (o->nan || o->have_hash) && !o->publish)
        missing = "--publish-control (for --nan and --hash)";
    if (missing) {
        fprintf(stderr, "ives-intruder: missing %s\n", missing);
        intruder_usage(stderr);
        return INTRUDER_USAGE;
    }
    return 0;
}

/* A reader of topic name (type desc) in the partition, attached to the waitset. */
static dds_entity_t intruder_reader(struct intruder *x, const dds_topic_descriptor_t *desc, const char *name)
{
    /* the lab's QoS, so that it matches the lab's endpoints */
    dds_qos_t *q = lab_qos(DDS_HISTORY_KEEP_LAST, INTRUDER_DEPTH, DDS_DURABILITY_VOLATILE);
    dds_entity_t topic = dds_create_topic(x->participant, desc, name, NULL, NULL);
    dds_entity_t r = topic < 0 ? topic : dds_create_reader(x->subscriber, topic, q, NULL);
    dds_delete_qos(q);
    if (r == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) {
        /* an identity without that topic still listens to the others */
        printf("intruder: reader refused: %s: %s\n", name, dds_strretcode(r));
        return 0;
    }
    if (r < 0) {
        fprintf(stderr, "ives-intruder: the reader of %s: %s\n", name, dds_strretcode(r));
        return r;
    }
    dds_entity_t rc = dds_create_readcondition(r, DDS_ANY_STATE);
    dds_return_t ret = rc < 0 ? rc : dds_waitset_attach(x->waitset, rc, 0);
    if (ret < 0) {
        fprintf(stderr, "ives-intruder: the read condition of %s: %s\n", name, dds_strretcode(ret));
        return ret;
    }
    return r;
}

/* A writer of topic name, or the DDS error (refused by access control, say). */
static dds_entity_t intruder_writer(struct intruder *x, const dds_topic_descriptor_t *desc, const char *name,
                                    dds_qos_t *q)
{
    dds_entity_t topic = dds_create_topic(x->participant, desc, name, NULL, NULL);
    dds_entity_t w = topic < 0 ? topic : dds_create_writer(x->publisher, topic, q, NULL);
    dds_delete_qos(q);
    return w;
}

/* One command of u_n for the plant state ps, stamped ahead of it. */
static int intruder_write_control(struct intruder *x, const ives_PlantState *ps)
{
    ives_Control c;
    memset(&c, 0, sizeof c);
    snprintf(c.run_id, sizeof c.run_id, "%s", x->o.run_id);
    c.run_index = ps->run_index;
    c.t_ns = ps->t_ns + INTRUDER_AHEAD_NS;
    c.seq = x->control_seq;
    c.scenario_hash = x->o.have_hash ? x->o.hash : x->plant_hash;
    c.wall_ns = ives_mono_ns();
    c.u_n = x->o.nan ? NAN : x->o.u_n;
    c.u_raw_n = c.u_n;
    c.tau_sched_ms = -1.0;
    c.state_wall_ns = ps->wall_ns;
    c.state_t_ns = ps->t_ns;
    dds_return_t rc = dds_write(x->control_writer, &c);
    if (rc < 0) {
        printf("intruder: writer refused: %s\n", dds_strretcode(rc));
        return INTRUDER_REFUSED;
    }
    x->control_seq++;
    return 0;
}

/* Takes what arrived on every reader; a plant state of the run may be
 * answered with a command. */
static int intruder_take(struct intruder *x)
{
    const dds_entity_t readers[] = {x->plant_reader, x->control_reader, x->status_reader};
    uint64_t *counts[] = {&x->n_plant, &x->n_control, &x->n_status};
    for (size_t k = 0; k < sizeof readers / sizeof readers[0]; k++) {
        if (readers[k] <= 0)
            continue;
        for (;;) {
            void *ptrs[16] = {NULL};
            dds_sample_info_t info[16];
            dds_return_t n = dds_take(readers[k], ptrs, info, 16, 16);
            if (n < 0) {
                fprintf(stderr, "ives-intruder: dds_take: %s\n", dds_strretcode(n));
                return INTRUDER_DDS;
            }
            if (n == 0)
                break;
            int rc = 0;
            for (int i = 0; i < n && rc == 0; i++) {
                if (!info[i].valid_data)
                    continue;
                (*counts[k])++;
                if (readers[k] != x->plant_reader)
                    continue;
                const ives_PlantState *ps = ptrs[i];
                if (!x->have_plant) {
                    x->have_plant = true;
                    x->plant_hash = ps->scenario_hash;
                }
                if (x->control_writer > 0)
                    rc = intruder_write_control(x, ps);
            }
            dds_return_loan(readers[k], ptrs, n);
            if (rc != 0)
                return rc;
        }
    }
    return 0;
}

/* How many readers of another participant the writer has matched (with
 * --listen, its own status reader matches it too). */
static dds_return_t intruder_foreign_readers(struct intruder *x, dds_entity_t writer)
{
    dds_guid_t self;
    dds_instance_handle_t ih[64];
    dds_return_t n = dds_get_guid(x->participant, &self);
    if (n >= 0)
        n = dds_get_matched_subscriptions(writer, ih, 64);
    if (n < 0)
        return n;
    dds_return_t count = 0;
    for (dds_return_t i = 0; i < n && i < 64; i++) {
        dds_builtintopic_endpoint_t *e = dds_get_matched_subscription_data(writer, ih[i]);
        if (!e)
            continue; /* gone since */
        count += memcmp(e->participant_key.v, self.v, sizeof self.v) != 0;
        dds_builtintopic_free_endpoint(e);
    }
    return count;
}

/* The forged status, once a reader has matched; 0 also while none has. */
static int intruder_forge(struct intruder *x)
{
    dds_return_t readers = intruder_foreign_readers(x, x->status_writer);
    if (readers < 0) {
        fprintf(stderr, "ives-intruder: matched readers: %s\n", dds_strretcode(readers));
        return INTRUDER_DDS;
    }
    if (readers == 0)
        return 0;
    ives_Status st;
    memset(&st, 0, sizeof st);
    snprintf(st.run_id, sizeof st.run_id, "%s", x->o.run_id);
    snprintf(st.service, sizeof st.service, "%s", x->o.forge_service);
    st.scenario_hash = x->o.have_hash ? x->o.hash : x->plant_hash;
    st.state = x->o.forge_state;
    st.pid = 4242;
    snprintf(st.message, sizeof st.message, "forged");
    st.culprit = -1;
    dds_return_t rc = dds_write(x->status_writer, &st);
    if (rc < 0) {
        printf("intruder: writer refused: %s\n", dds_strretcode(rc));
        return INTRUDER_REFUSED;
    }
    x->forged = true;
    printf("intruder: forged status %s %s (pid 4242) to %d reader(s)\n", x->o.forge_service,
           x->o.forge_state == ives_SERVICE_FAILED ? "FAILED" : x->o.forge_state == ives_SERVICE_DONE ? "DONE"
                                                                                                      : "STOPPED",
           (int)readers);
    fflush(stdout);
    return 0;
}

/* How many of a builtin reader's participants (by their key) or endpoints
 * (by_participant_key) are not this participant's own. */
static int intruder_count_builtin(struct intruder *x, dds_entity_t reader, bool by_participant_key,
                                  uint32_t *count)
{
    dds_guid_t self;
    dds_return_t rc = dds_get_guid(x->participant, &self);
    if (rc < 0)
        return rc;
    *count = 0;
    for (;;) {
        void *ptrs[32] = {NULL};
        dds_sample_info_t info[32];
        dds_return_t n = dds_take(reader, ptrs, info, 32, 32);
        if (n <= 0)
            return n;
        for (int i = 0; i < n; i++) {
            if (!info[i].valid_data)
                continue;
            const dds_guid_t *g = by_participant_key ? &((dds_builtintopic_endpoint_t *)ptrs[i])->participant_key
                                                     : &((dds_builtintopic_participant_t *)ptrs[i])->key;
            *count += memcmp(g->v, self.v, sizeof self.v) != 0;
        }
        dds_return_loan(reader, ptrs, n);
    }
}

static int intruder_setup(struct intruder *x)
{
    dds_return_t rc;
    x->waitset = dds_create_waitset(x->participant);
    if (x->waitset < 0) {
        fprintf(stderr, "ives-intruder: dds_create_waitset: %s\n", dds_strretcode(x->waitset));
        return INTRUDER_DDS;
    }
    dds_qos_t *pq = dds_create_qos();
    dds_qset_partition1(pq, x->o.partition);
    x->publisher = dds_create_publisher(x->participant, pq, NULL);
    x->subscriber = dds_create_subscriber(x->participant, pq, NULL);
    dds_delete_qos(pq);
    if (x->publisher < 0 || x->subscriber < 0) {
        fprintf(stderr, "ives-intruder: the publisher or subscriber: %s\n",
                dds_strretcode(x->publisher < 0 ? x->publisher : x->subscriber));
        return INTRUDER_DDS;
    }
    /* The control writer first: a refusal by access control is the answer,
     * whatever else happens. */
    if (x->o.publish || x->o.silent) {
        dds_qos_t *q = lab_qos(DDS_HISTORY_KEEP_ALL, 0, DDS_DURABILITY_VOLATILE);
        /* stronger than the readers' automatic liveliness, and a shorter
         * lease, so that they match it; never asserted, it lapses */
        if (x->o.silent)
            dds_qset_liveliness(q, DDS_LIVELINESS_MANUAL_BY_TOPIC, DDS_MSECS(500));
        x->control_writer = intruder_writer(x, &ives_Control_desc, ives_topic_name(IVES_T_CONTROL), q);
        if (x->control_writer < 0) {
            printf("intruder: writer refused: %s\n", dds_strretcode(x->control_writer));
            return INTRUDER_REFUSED;
        }
    }
    if (x->o.forge) {
        /* the lab's own status writer's */
        x->status_writer = intruder_writer(x, &ives_Status_desc, "ives_status", lab_status_qos(false));
        if (x->status_writer < 0) {
            printf("intruder: writer refused: %s\n", dds_strretcode(x->status_writer));
            return INTRUDER_REFUSED;
        }
    }
    if (x->o.silent_other) {
        bool status = strcmp(x->o.silent_other, "ives_status") == 0;
        x->silent_writer = status ? intruder_writer(x, &ives_Status_desc, x->o.silent_other, lab_status_qos(false))
                                  : intruder_writer(x, &ives_RunStats_desc, x->o.silent_other,
                                                    lab_qos(DDS_HISTORY_KEEP_ALL, 0, DDS_DURABILITY_VOLATILE));
        if (x->silent_writer < 0) {
            printf("intruder: writer refused: %s\n", dds_strretcode(x->silent_writer));
            return INTRUDER_REFUSED;
        }
    }
    if (x->o.listen || x->o.publish)
        if ((x->plant_reader = intruder_reader(x, &ives_PlantState_desc, ives_topic_name(IVES_T_PLANT_STATE))) < 0)
            return INTRUDER_DDS;
    if (x->o.listen) {
        if ((x->control_reader = intruder_reader(x, &ives_Control_desc, ives_topic_name(IVES_T_CONTROL))) < 0 ||
            (x->status_reader = intruder_reader(x, &ives_Status_desc, "ives_status")) < 0)
            return INTRUDER_DDS;
        x->part_reader = dds_create_reader(x->participant, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, NULL, NULL);
        x->pub_reader = dds_create_reader(x->participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, NULL, NULL);
        rc = x->part_reader < 0 ? x->part_reader : x->pub_reader;
        if (rc < 0) {
            fprintf(stderr, "ives-intruder: the builtin readers: %s\n", dds_strretcode(rc));
            return INTRUDER_DDS;
        }
    }
    return 0;
}

/* The modes, until S s pass (a forge alone: 1 s after it was written). */
static int intruder_run(struct intruder *x)
{
    const double t0 = ives_clock_s(), end = t0 + x->o.seconds;
    double forge_end = 0.0;
    for (;;) {
        double now = ives_clock_s();
        bool only_forge = !x->o.listen && !x->o.publish;
        if (intruder_stop || now >= end || (only_forge && x->forged && now >= forge_end))
            break;
        dds_return_t rc = dds_waitset_wait(x->waitset, NULL, 0, DDS_MSECS(10));
        if (rc < 0) {
            fprintf(stderr, "ives-intruder: dds_waitset_wait: %s\n", dds_strretcode(rc));
            return INTRUDER_DDS;
        }
        int got = intruder_take(x);
        if (got != 0)
            return got;
        if (x->o.silent || x->o.silent_other) {
            dds_return_t readers = intruder_foreign_readers(x, x->o.silent ? x->control_writer : x->silent_writer);
            if (readers < 0) {
                fprintf(stderr, "ives-intruder: matched readers: %s\n", dds_strretcode(readers));
                return INTRUDER_DDS;
            }
            if (readers > x->silent_matched)
                x->silent_matched = (int)readers;
        }
        if (x->o.forge && !x->forged) {
            if ((got = intruder_forge(x)) != 0)
                return got;
            if (x->forged) {
                /* the participant stays a moment, so that the sample is delivered */
                forge_end = ives_clock_s() + 1.0;
                if (forge_end > end)
                    forge_end = end;
            }
        }
    }
    int rc = 0;
    const double stayed = ives_clock_s() - t0;
    if (x->o.forge && !x->forged) {
        printf("intruder: no ives_status reader matched within %.1f s\n", stayed);
        rc = INTRUDER_NOTHING;
    }
    if (x->o.silent || x->o.silent_other) {
        printf("intruder: a silent %s writer, matched by up to %d reader(s)\n",
               x->o.silent ? ives_topic_name(IVES_T_CONTROL) : x->o.silent_other, x->silent_matched);
        if (x->silent_matched == 0)
            rc = INTRUDER_NOTHING;
    }
    if (x->o.publish) {
        if (!x->have_plant) {
            printf("intruder: no ives_plant_state sample within %.1f s\n", stayed);
            rc = INTRUDER_NOTHING;
        } else {
            printf("intruder: wrote %" PRIu64 " control samples\n", x->control_seq);
        }
    }
    if (x->o.listen) {
        uint32_t np = 0, nw = 0;
        dds_return_t e = intruder_count_builtin(x, x->part_reader, false, &np);
        if (e >= 0)
            e = intruder_count_builtin(x, x->pub_reader, true, &nw);
        if (e < 0) {
            fprintf(stderr, "ives-intruder: the builtin topics: %s\n", dds_strretcode(e));
            return INTRUDER_DDS;
        }
        printf("intruder: discovered %u participants, %u writers; received plant_state %" PRIu64 ", control %" PRIu64
               ", status %" PRIu64 "\n", (unsigned)np, (unsigned)nw, x->n_plant, x->n_control, x->n_status);
    }
    return rc;
}

int main(int argc, char **argv)
{
    static struct intruder x;
    int rc = intruder_parse(&x.o, argc, argv);
    if (rc != 0)
        return rc < 0 ? 0 : rc;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = intruder_on_signal;
    sigemptyset(&sa.sa_mask);
    /* A shell starts background jobs with SIGINT ignored: take it anyway. */
    if (sigaction(SIGTERM, &sa, NULL) != 0 || sigaction(SIGINT, &sa, NULL) != 0) {
        fprintf(stderr, "ives-intruder: sigaction failed\n");
        return INTRUDER_DDS;
    }
    x.participant = dds_create_participant((dds_domainid_t)x.o.domain, NULL, NULL);
    if (x.participant < 0) {
        fprintf(stderr, "ives-intruder: dds_create_participant (domain %d): %s\n", x.o.domain,
                dds_strretcode(x.participant));
        return INTRUDER_DDS;
    }
    rc = intruder_setup(&x);
    if (rc == 0)
        rc = intruder_run(&x);
    fflush(stdout);
    /* deleting the participant frees every entity */
    dds_return_t d = dds_delete(x.participant);
    if (d < 0 && rc == 0) {
        fprintf(stderr, "ives-intruder: dds_delete: %s\n", dds_strretcode(d));
        rc = INTRUDER_DDS;
    }
    return rc;
}
