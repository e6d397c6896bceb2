/*
 * ives_lab: the lab's DDS layer and its lockstep protocol
 * (docs/architecture.md, "Lockstep over DDS"; docs/topics.md for the QoS).
 *
 * Protocol in brief. Every sample is stamped with its simulation time; a
 * service at boundary t_n asks for the sample of each input stamped exactly
 * floor(t_n / P_in) * P_in and blocks until it has it. Samples from one
 * writer arrive in order (reliable, keep-all), so a stamp that is skipped is
 * a lost sample, not a late one. No process waits on a clock, only on data.
 */
#include "ives_lab.h"

#include <stddef.h>
#include <inttypes.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "dds/dds.h"
#include "ives.h"
#include "ives_array.h"
#include "ives_clock.h"
#include "ives_lab_node.h"
#include "ives_num.h"
#include "ives_lab_topics.h"
#include "ives_scenario.h"

const char ives_lab_opts_usage[] =
    "  --run-id ID   lab run id: key and partition of every sample (default \"ives\")\n"
    "  --domain N    DDS domain id (default: the Cyclone DDS configuration's)\n"
    "  --timeout S   longest wait for the start or for any one input, s (default 60)\n";

void ives_lab_opts_default(struct ives_lab_opts *o)
{
    memset(o, 0, sizeof *o);
    snprintf(o->run_id, sizeof o->run_id, "ives");
    o->domain = -1;
    o->timeout_s = 60.0;
    o->log = stderr;
}

int ives_lab_parse_opt(struct ives_lab_opts *o, int argc, char **argv, int *i, struct ives_err *err)
{
    const char *a = argv[*i];
    if (strcmp(a, "--run-id") != 0 && strcmp(a, "--domain") != 0 && strcmp(a, "--timeout") != 0)
        return 0;
    if (*i + 1 >= argc)
        return ives_err_set(err, "%s needs a value", a);
    const char *v = argv[++*i];
    char *end = NULL;
    if (strcmp(a, "--run-id") == 0) {
        size_t n = strlen(v);
        if (n == 0 || n >= sizeof o->run_id)
            return ives_err_set(err, "--run-id %s: expected 1 to %zu characters", v, sizeof o->run_id - 1);
        for (size_t k = 0; k < n; k++)
            if (!((v[k] >= 'a' && v[k] <= 'z') || (v[k] >= 'A' && v[k] <= 'Z') ||
                  (v[k] >= '0' && v[k] <= '9') || v[k] == '-' || v[k] == '_' || v[k] == '.'))
                return ives_err_set(err, "--run-id %s: only letters, digits, '-', '_' and '.' are allowed", v);
        memcpy(o->run_id, v, n + 1);
    } else if (strcmp(a, "--domain") == 0) {
        long d = strtol(v, &end, 10);
        /* Cyclone maps domain d to UDP ports 7400 + 250 d + ...: 232 is the last that fits. */
        if (!end || *end || d < 0 || d > 232)
            return ives_err_set(err, "--domain %s: expected an integer from 0 to 232", v);
        o->domain = (int)d;
    } else {
        double t = 0.0;
        const char *why = NULL;
        if (ives_num_parse(v, &t, &why) < 0)
            return ives_err_set(err, "--timeout %s: value %s; expected seconds in (0, 86400]", v, why);
        if (t <= 0.0 || t > 86400.0)
            return ives_err_set(err, "--timeout %s: expected seconds in (0, 86400]", v);
        o->timeout_s = t;
    }
    return 1;
}

/* Signals ---------------------------------------------------------------- */

/* A signal is the process's, and so is this state: the signal taken, and
 * the guard condition of each service of the process (a container runs
 * several) that the sigwait thread triggers, 0 in a free slot. */
#define LAB_GUARDS 8
static atomic_int lab_signal_received;
static atomic_int lab_guards[LAB_GUARDS];

static void lab_guard_register(dds_entity_t gc)
{
    for (int i = 0; i < LAB_GUARDS; i++) {
        int free_slot = 0;
        if (atomic_compare_exchange_strong(&lab_guards[i], &free_slot, (int)gc))
            return;
    }
    /* more services than slots: this one hears of a signal at its next tick
     * (every wait also polls lab_signalled) */
}

static void lab_guard_unregister(dds_entity_t gc)
{
    for (int i = 0; i < LAB_GUARDS; i++) {
        int mine = (int)gc;
        if (atomic_compare_exchange_strong(&lab_guards[i], &mine, 0))
            return;
    }
}

static void *lab_signal_thread(void *arg)
{
    sigset_t *set = arg;
    for (;;) {
        int sig = 0;
        if (sigwait(set, &sig) != 0)
            continue;
        atomic_store(&lab_signal_received, sig);
        for (int i = 0; i < LAB_GUARDS; i++) {
            dds_entity_t gc = (dds_entity_t)atomic_load(&lab_guards[i]);
            if (gc > 0)
                (void)dds_set_guardcondition(gc, true);
        }
    }
    return NULL;
}

int ives_lab_signals_init(struct ives_err *err)
{
    static sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    /* A shell starts background jobs with SIGINT ignored, and an ignored
     * signal is discarded even when blocked: restore the default so that
     * sigwait sees it. Blocked here, before Cyclone starts its threads, so
     * only the sigwait thread ever sees them. */
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    if (pthread_sigmask(SIG_BLOCK, &set, NULL) != 0)
        return ives_err_set(err, "pthread_sigmask failed");
    pthread_t th;
    if (pthread_create(&th, NULL, lab_signal_thread, &set) != 0)
        return ives_err_set(err, "cannot start the signal thread");
    pthread_detach(th);
    return 0;
}

bool lab_signalled(void)
{
    return atomic_load(&lab_signal_received) != 0;
}

int lab_blame(struct ives_err *err, enum ives_service culprit)
{
    if (err)
        err->culprit = 1 + (int)culprit;
    return -1;
}

/* The service a failed peer s owes its failure to, as its status says (the
 * first failure of a chain: a peer that stopped because of another passes
 * that one on), else s itself. */
static enum ives_service lab_peer_culprit(const struct ives_lab *l, enum ives_service s)
{
    return l->peer_culprit[s] >= 0 ? (enum ives_service)l->peer_culprit[s] : s;
}

/* Whether a peer's STOPPED is this process's own Ctrl-C, seen first through
 * the peer: the signal to the whole process group may arrive a moment later. */
bool lab_signal_follows(void)
{
    for (int i = 0; i < 4 && !lab_signalled(); i++) {
        struct timespec ts = {0, 25000000};
        nanosleep(&ts, NULL);
    }
    return lab_signalled();
}

/* Every lab writer and reader is reliable and automatic-liveliness; the data
 * topics keep all in lockstep and a bounded last N in real time (volatile),
 * the status writer keeps its last and its reader all (transient-local). */
dds_qos_t *lab_qos(dds_history_kind_t history, int32_t depth, dds_durability_kind_t durability)
{
    dds_qos_t *q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, LAB_MAX_BLOCKING_NS);
    dds_qset_history(q, history, depth);
    dds_qset_durability(q, durability);
    dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, LAB_LEASE_NS);
    return q;
}

dds_qos_t *lab_status_qos(bool reader)
{
    return reader ? lab_qos(DDS_HISTORY_KEEP_ALL, 0, DDS_DURABILITY_TRANSIENT_LOCAL)
                  : lab_qos(DDS_HISTORY_KEEP_LAST, 1, DDS_DURABILITY_TRANSIENT_LOCAL);
}

int lab_status_put(struct ives_lab *l, ives_ServiceState state, int64_t start_ns, const char *message,
                   int culprit, struct ives_err *err)
{
    ives_Status st;
    memset(&st, 0, sizeof st);
    snprintf(st.run_id, sizeof st.run_id, "%s", l->o.run_id);
    snprintf(st.service, sizeof st.service, "%s", lab_service_name(l->self));
    st.run_index = l->run_index;
    st.t_ns = l->t_ns;
    st.seq = l->status_seq++;
    st.scenario_hash = l->hash;
    st.state = state;
    st.pid = (int32_t)getpid();
    st.start_ns = start_ns;
    snprintf(st.message, sizeof st.message, "%s", message ? message : "");
    st.culprit = (int16_t)culprit;
    DDS_CHECK(dds_write(l->status_writer, &st), "writing the status");
    return 0;
}

static int lab_create_endpoints(struct ives_lab *l, struct ives_err *err)
{
    dds_qos_t *pq = dds_create_qos();
    dds_qset_partition1(pq, l->o.run_id);
    l->publisher = dds_create_publisher(l->participant, pq, NULL);
    l->subscriber = dds_create_subscriber(l->participant, pq, NULL);
    dds_delete_qos(pq);
    DDS_CHECK(l->publisher, "dds_create_publisher");
    DDS_CHECK(l->subscriber, "dds_create_subscriber");
    l->guard = dds_create_guardcondition(l->participant);
    DDS_CHECK(l->guard, "dds_create_guardcondition");

    dds_qos_t *sq = lab_status_qos(false);
    l->status_topic = dds_create_topic(l->participant, &ives_Status_desc, lab_status_topic, sq, NULL);
    if (l->status_topic < 0) {
        dds_delete_qos(sq);
        DDS_CHECK(l->status_topic, "dds_create_topic ives_status");
    }
    l->status_writer = dds_create_writer(l->publisher, l->status_topic, sq, NULL);
    dds_delete_qos(sq);
    sq = lab_status_qos(true);
    l->status_reader = dds_create_reader(l->subscriber, l->status_topic, sq, NULL);
    dds_delete_qos(sq);
    DDS_CHECK(l->status_writer, "dds_create_writer ives_status");
    DDS_CHECK(l->status_reader, "dds_create_reader ives_status");
    l->status_readcond = dds_create_readcondition(l->status_reader, DDS_ANY_STATE);
    DDS_CHECK(l->status_readcond, "dds_create_readcondition ives_status");
    l->status_waitset = dds_create_waitset(l->participant);
    DDS_CHECK(l->status_waitset, "dds_create_waitset");
    DDS_CHECK(dds_waitset_attach(l->status_waitset, l->status_readcond, 0), "dds_waitset_attach");
    DDS_CHECK(dds_waitset_attach(l->status_waitset, l->guard, 0), "dds_waitset_attach");

    /* Lockstep keeps every sample (a reader that falls behind slows its
     * writer). Real time never blocks a writer: a reader keeps the newest
     * RT_DEPTH samples, and one that falls behind loses the oldest, which
     * its sequence numbers then count as lost. The recorder, which must see
     * every sample, has the deeper cache. */
    dds_qos_t *dq = l->realtime ? lab_qos(DDS_HISTORY_KEEP_LAST,
                                          l->self == IVES_S_RECORDER ? LAB_RT_RECORDER_DEPTH : LAB_RT_DEPTH,
                                          DDS_DURABILITY_VOLATILE)
                                : lab_qos(DDS_HISTORY_KEEP_ALL, 0, DDS_DURABILITY_VOLATILE);
    if (l->realtime) {
        /* every service's account of each run, for the recorder */
        dds_qos_t *kq = lab_qos(DDS_HISTORY_KEEP_ALL, 0, DDS_DURABILITY_VOLATILE);
        l->stats_topic = dds_create_topic(l->participant, &ives_RunStats_desc, lab_stats_topic, kq, NULL);
        if (l->stats_topic >= 0 && lab_writes_stats(l->self))
            l->stats_writer = dds_create_writer(l->publisher, l->stats_topic, kq, NULL);
        if (l->stats_topic >= 0 && !lab_writes_stats(l->self))
            l->stats_reader = dds_create_reader(l->subscriber, l->stats_topic, kq, NULL);
        dds_delete_qos(kq);
        if (l->stats_topic < 0 || l->stats_writer < 0 || l->stats_reader < 0) {
            dds_delete_qos(dq);
            return ives_err_set(err, "the ives_run_stats topic: %s",
                                dds_strretcode(l->stats_topic < 0 ? l->stats_topic
                                               : l->stats_writer < 0 ? l->stats_writer : l->stats_reader));
        }
    }
    for (int t = 0; t < IVES_NTOPICS; t++) {
        const struct ives_topic_info *ti = &ives_topic_table[t];
        bool r = ives_service_reads(l->self, (enum ives_topic)t);
        bool w = ives_service_writes(l->self, (enum ives_topic)t);
        if (!r && !w)
            continue;
        dds_entity_t topic = dds_create_topic(l->participant, ti->desc, ti->name, dq, NULL);
        if (topic < 0) {
            dds_delete_qos(dq);
            return ives_err_set(err, "dds_create_topic %s: %s", ti->name, dds_strretcode(topic));
        }
        if (w) {
            struct lab_output *o = &l->out[t];
            o->writer = dds_create_writer(l->publisher, topic, dq, NULL);
            o->idl = calloc(1, ti->idl_size);
            o->scratch = ti->scratch_size ? calloc(1, ti->scratch_size) : NULL;
            if (o->writer < 0 || !o->idl || (ti->scratch_size && !o->scratch)) {
                dds_delete_qos(dq);
                return ives_err_set(err, "dds_create_writer %s: %s", ti->name,
                                    o->writer < 0 ? dds_strretcode(o->writer) : "out of memory");
            }
        }
        if (r) {
            struct lab_input *in = &l->in[t];
            in->reader = dds_create_reader(l->subscriber, topic, dq, NULL);
            if (in->reader < 0) {
                dds_delete_qos(dq);
                return ives_err_set(err, "dds_create_reader %s: %s", ti->name, dds_strretcode(in->reader));
            }
            in->readcond = dds_create_readcondition(in->reader, DDS_ANY_STATE);
            in->waitset = dds_create_waitset(l->participant);
            if (in->readcond < 0 || in->waitset < 0) {
                dds_delete_qos(dq);
                return ives_err_set(err, "waitset of %s: %s", ti->name,
                                    dds_strretcode(in->readcond < 0 ? in->readcond : in->waitset));
            }
            /* One waitset per input, so that data waiting on another topic
             * does not wake this wait. */
            dds_return_t rc = dds_waitset_attach(in->waitset, in->readcond, 0);
            if (rc >= 0)
                rc = dds_waitset_attach(in->waitset, l->status_readcond, 0);
            if (rc >= 0)
                rc = dds_waitset_attach(in->waitset, l->guard, 0);
            if (rc < 0) {
                dds_delete_qos(dq);
                return ives_err_set(err, "dds_waitset_attach: %s", dds_strretcode(rc));
            }
        }
    }
    dds_delete_qos(dq);
    return 0;
}

static void lab_free_memory(struct ives_lab *l)
{
    if (l->rt_ops)
        l->rt_ops->free(l);
    pthread_mutex_destroy(&l->pin_lock);
    for (int t = 0; t < IVES_NTOPICS; t++) {
        struct lab_input *in = &l->in[t];
        for (size_t i = 0; i < in->q_len; i++)
            free(in->q[i].mem);
        lab_pool_free(&in->pool);
        free(in->q);
        free(l->out[t].idl);
        free(l->out[t].scratch);
    }
    free(l);
}

/*
 * Cyclone DDS matches a remote secure participant only against a local one
 * (proxy_participant_has_pp_match), and this process's participant exists
 * for it only once the security plugins have validated its identity and
 * permissions: tens of ms after the domain's sockets began to receive. The
 * lab's processes start together, so their peers' announcements (SPDP) come
 * in that window, and Cyclone drops each with the warning "Remote secure
 * participant GUID not allowed"; the peer's next announcement goes through
 * authentication as any does. Read as the refusal of an intruder, those warnings mislead.
 * So while the participant is being created, and only then, they are
 * collected and logged after it as one line that says what they are
 * (docs/security.md). Every other message goes out as Cyclone's own sink
 * writes it, and a trace file, if configured, still gets them all.
 */
#define LAB_EARLY_MAX 16
static struct {
    pthread_mutex_t lock;
    int n;                                 /* announcements dropped */
    char guid[LAB_EARLY_MAX][LAB_GUID_STR]; /* the first ones' senders */
} lab_early = {.lock = PTHREAD_MUTEX_INITIALIZER};

static void lab_early_sink(void *user, const dds_log_data_t *d)
{
    static const char head[] = "Remote secure participant ", tail[] = " not allowed";
    const size_t hl = sizeof head - 1, tl = sizeof tail - 1;
    unsigned g[4];
    (void)user;
    if (d->priority == DDS_LC_WARNING && d->size > hl + tl && strncmp(d->message, head, hl) == 0 &&
        memcmp(d->message + d->size - tl, tail, tl) == 0 &&
        sscanf(d->message + hl, "%x:%x:%x:%x", &g[0], &g[1], &g[2], &g[3]) == 4) {
        pthread_mutex_lock(&lab_early.lock);
        /* as the peers pinned are logged (ives_lab_pin.c), to compare */
        if (lab_early.n < LAB_EARLY_MAX)
            snprintf(lab_early.guid[lab_early.n], LAB_GUID_STR, "%08x:%08x:%08x:%08x", g[0], g[1], g[2], g[3]);
        lab_early.n++;
        pthread_mutex_unlock(&lab_early.lock);
        return;
    }
    /* Cyclone's default sink: its header, the message and the newline */
    (void)fwrite(d->message - d->hdrsize, 1, d->hdrsize + d->size + 1, stderr);
    (void)fflush(stderr);
}

/* Cyclone's log sink is the process's: one participant is made at a time. */
static pthread_mutex_t lab_create_lock = PTHREAD_MUTEX_INITIALIZER;

/* dds_create_participant, with the early announcements' warnings collected
 * (lab_early_sink) and then logged as what they are. */
static dds_entity_t lab_create_participant(const struct ives_lab *l, dds_domainid_t domain)
{
    pthread_mutex_lock(&lab_create_lock);
    lab_early.n = 0;
    dds_set_log_sink(lab_early_sink, NULL);
    dds_entity_t pp = dds_create_participant(domain, NULL, NULL);
    /* no thread is in lab_early_sink once this returns */
    dds_set_log_sink(NULL, NULL);
    int early = lab_early.n;
    char guids[LAB_EARLY_MAX][LAB_GUID_STR];
    memcpy(guids, lab_early.guid, sizeof guids);
    pthread_mutex_unlock(&lab_create_lock);
    if (early > 0) {
        char list[LAB_EARLY_MAX * (LAB_GUID_STR + 2)] = "";
        for (int i = 0, len = 0; i < early && i < LAB_EARLY_MAX; i++)
            len += snprintf(list + len, sizeof list - (size_t)len, "%s%s", i ? ", " : "", guids[i]);
        fprintf(l->o.log, "ives-%s: before this process had its participant, Cyclone DDS refused %d announcement%s "
                "of secure participants, as it does while it has no local participant to match them with "
                "(\"Remote secure participant ... not allowed\"): %s%s. This says nothing of them: each goes "
                "through authentication at its next announcement (docs/security.md); compare with the peers "
                "pinned\n",
                lab_service_name(l->self), early, early == 1 ? "" : "s", list,
                early > LAB_EARLY_MAX ? ", ..." : "");
    }
    return pp;
}

int ives_lab_open(struct ives_lab **out, enum ives_service self, const struct ives_lab_opts *o,
                  uint64_t scenario_hash, bool realtime, struct ives_err *err)
{
    *out = NULL;
    struct ives_lab *l = calloc(1, sizeof *l);
    if (!l)
        return ives_err_set(err, "out of memory");
    l->self = self;
    l->realtime = realtime;
    l->o = *o;
    l->hash = scenario_hash;
    for (int s = 0; s < IVES_NSERVICES; s++)
        l->peer_state[s] = l->peer_culprit[s] = -1;
    pthread_mutex_init(&l->pin_lock, NULL);
    l->participant = lab_create_participant(l, o->domain < 0 ? DDS_DOMAIN_DEFAULT : (dds_domainid_t)o->domain);
    if (l->participant < 0) {
        ives_err_set(err, "dds_create_participant (domain %d): %s", o->domain,
                     dds_strretcode(l->participant));
        goto out_free_lab;
    }
    dds_return_t grc = dds_get_guid(l->participant, &l->self_guid);
    if (grc < 0) {
        ives_err_set(err, "dds_get_guid: %s", dds_strretcode(grc));
        goto out_delete_participant;
    }
    if (lab_create_endpoints(l, err) < 0)
        goto out_delete_participant;
    lab_guard_register(l->guard);
    if (lab_signalled())
        (void)dds_set_guardcondition(l->guard, true);
    *out = l;
    return 0;

out_delete_participant:
    dds_delete(l->participant);
out_free_lab:
    lab_free_memory(l);
    return -1;
}

void ives_lab_log_start(const struct ives_lab *l, FILE *out, const char *rate)
{
    char in[256] = "", outs[256] = "";
    for (int t = 0; t < IVES_NTOPICS; t++) {
        char *dst = ives_service_reads(l->self, (enum ives_topic)t) ? in
                    : ives_service_writes(l->self, (enum ives_topic)t) ? outs : NULL;
        if (!dst)
            continue;
        size_t n = strlen(dst);
        snprintf(dst + n, 256 - n, "%s%s", n ? ", " : "", ives_topic_table[t].name);
    }
    char domain[32];
    if (l->o.domain < 0)
        snprintf(domain, sizeof domain, "default");
    else
        snprintf(domain, sizeof domain, "%d", l->o.domain);
    fprintf(out, "ives-%s: run %s, domain %s, pid %ld: %s; reads %s; writes %s\n",
            lab_service_name(l->self), l->o.run_id, domain, (long)getpid(), rate,
            in[0] ? in : "-", outs[0] ? outs : "-");
    fflush(out);
}

/* Batches of 8 statuses one look takes at most: the reader keeps every
 * sample (lab_status_qos), so a flood of another program's statuses must
 * not hold the process here; what is left waits for the next look, which
 * the read condition makes come at once. */
#define LAB_STATUS_BATCHES 64

ives_return_t lab_poll_status(struct ives_lab *l, struct ives_err *err)
{
    for (int batch = 0; batch < LAB_STATUS_BATCHES; batch++) {
        void *ptrs[8] = {NULL};
        dds_sample_info_t info[8];
        dds_return_t n = dds_take(l->status_reader, ptrs, info, 8, 8);
        if (n < 0)
            return ives_err_set(err, "taking the status: %s", dds_strretcode(n));
        if (n == 0)
            break;
        for (int i = 0; i < n; i++) {
            const ives_Status *st = ptrs[i];
            if (!info[i].valid_data || strcmp(st->run_id, l->o.run_id) != 0)
                continue;
            for (int s = 0; s < IVES_NSERVICES; s++) {
                if (strcmp(st->service, lab_service_name(s)) != 0 || s == (int)l->self)
                    continue;
                /* only the participant pinned for s speaks for it */
                int believed = lab_pin_status(l, s, info[i].publication_handle, (int)st->pid, (int)st->state, err);
                if (believed < 0) {
                    dds_return_loan(l->status_reader, ptrs, n);
                    return -1;
                }
                if (!believed)
                    continue;
                l->peer_state[s] = (int)st->state;
                l->peer_pid[s] = st->pid;
                l->peer_run[s] = st->run_index;
                l->peer_start_ns[s] = st->start_ns;
                snprintf(l->peer_message[s], sizeof l->peer_message[s], "%s", st->message);
                l->peer_culprit[s] = st->culprit >= 0 && st->culprit < IVES_NSERVICES ? st->culprit : -1;
                if (st->scenario_hash != l->hash) {
                    /* the message first: the loan is gone once returned */
                    ives_err_set(err, "the %s (pid %d) runs another scenario (hash %016" PRIx64
                                 ", ours %016" PRIx64 "): start every service with the same "
                                 "scenario and --set options", lab_service_name(s),
                                 (int)st->pid, st->scenario_hash, l->hash);
                    dds_return_loan(l->status_reader, ptrs, n);
                    return -1;
                }
            }
        }
        dds_return_loan(l->status_reader, ptrs, n);
    }
    /* a foreign writer counts whether it sent a status or not, as on the
     * data topics (docs/reliability.md, "Fault model") */
    if (l->handshake_done && lab_pin_sort_lab_writers(l, true, err) < 0)
        return -1;
    for (int s = 0; s < IVES_NSERVICES; s++) {
        /* A peer that stopped because of another passes that one's message on:
         * report the first failure, not the chain. */
        if (l->peer_state[s] == ives_SERVICE_FAILED &&
            strncmp(l->peer_message[s], LAB_STOPPING, strlen(LAB_STOPPING)) == 0) {
            ives_err_set(err, "%s", l->peer_message[s]);
            return lab_blame(err, lab_peer_culprit(l, (enum ives_service)s));
        }
        if (l->peer_state[s] == ives_SERVICE_FAILED) {
            ives_err_set(err, LAB_STOPPING "the %s (pid %d) failed: %s", lab_service_name(s), l->peer_pid[s],
                         l->peer_message[s]);
            return lab_blame(err, lab_peer_culprit(l, (enum ives_service)s));
        }
        if (l->peer_state[s] == ives_SERVICE_STOPPED) {
            ives_err_set(err, LAB_STOPPING "the %s (pid %d) was stopped by a signal", lab_service_name(s),
                         l->peer_pid[s]);
            return lab_blame(err, (enum ives_service)s);
        }
    }
    return 0;
}

ives_return_t ives_lab_handshake(struct ives_lab *l, struct ives_err *err)
{
    const double deadline = ives_clock_s() + l->o.timeout_s;
    bool announced = false;
    for (;;) {
        if (lab_signalled())
            return IVES_RC_STOPPED;
        if (lab_poll_status(l, err) < 0)
            return lab_signal_follows() ? IVES_RC_STOPPED : -1;
        char missing[512] = "";
        size_t len = 0;
        /* Every process's status reader, our own included, must see our
         * READY and later our end. */
        dds_publication_matched_status_t spm;
        DDS_CHECK(dds_get_publication_matched_status(l->status_writer, &spm), "matched status");
        if ((int)spm.current_count < IVES_NSERVICES)
            len += (size_t)snprintf(missing, sizeof missing, "ives_status readers %d of %d",
                                    (int)spm.current_count, IVES_NSERVICES);
        if (l->stats_reader > 0) {
            dds_subscription_matched_status_t km;
            DDS_CHECK(dds_get_subscription_matched_status(l->stats_reader, &km), "matched status");
            if ((int)km.current_count < IVES_NSERVICES - 1)
                len += (size_t)snprintf(missing + len, sizeof missing - len, "%sives_run_stats writers %d of %d",
                                        len ? ", " : "", (int)km.current_count, IVES_NSERVICES - 1);
        }
        if (l->stats_writer > 0) {
            dds_publication_matched_status_t km;
            DDS_CHECK(dds_get_publication_matched_status(l->stats_writer, &km), "matched status");
            if (km.current_count < 1)
                len += (size_t)snprintf(missing + len, sizeof missing - len, "%sives_run_stats reader (the recorder)",
                                        len ? ", " : "");
        }
        for (int t = 0; t < IVES_NTOPICS; t++) {
            const char *name = ives_topic_table[t].name;
            if (l->out[t].writer > 0) {
                dds_publication_matched_status_t pm;
                DDS_CHECK(dds_get_publication_matched_status(l->out[t].writer, &pm), "matched status");
                int want = lab_readers_of((enum ives_topic)t);
                if ((int)pm.current_count < want)
                    len += (size_t)snprintf(missing + len, sizeof missing - len, "%s%s readers %d of %d",
                                            len ? ", " : "", name, (int)pm.current_count, want);
            }
            if (l->in[t].reader > 0) {
                dds_subscription_matched_status_t sm;
                DDS_CHECK(dds_get_subscription_matched_status(l->in[t].reader, &sm), "matched status");
                if (sm.current_count < 1)
                    len += (size_t)snprintf(missing + len, sizeof missing - len, "%s%s writer (the %s)",
                                            len ? ", " : "", name,
                                            lab_service_name(ives_topic_table[t].publisher));
            }
            if (len >= sizeof missing)
                len = sizeof missing - 1;
        }
        if (!missing[0] && !announced) {
            if (lab_status_put(l, ives_SERVICE_READY, 0, NULL, -1, err) < 0)
                return -1;
            announced = true;
        }
        bool all_ready = announced;
        for (int s = 0; s < IVES_NSERVICES; s++) {
            if (s == (int)l->self || l->peer_state[s] == ives_SERVICE_READY ||
                l->peer_state[s] == ives_SERVICE_DONE || l->peer_state[s] == ives_SERVICE_ARMED ||
                l->peer_state[s] == ives_SERVICE_START)
                continue;
            all_ready = false;
            if (announced)
                len += (size_t)snprintf(missing + len, sizeof missing - len, "%sREADY of the %s",
                                        len ? ", " : "", lab_service_name(s));
            if (len >= sizeof missing)
                len = sizeof missing - 1;
        }
        /* The counts above take any matched reader for a peer's, a foreign
         * one too. The data are volatile: a peer's reader that its writer
         * matches only after the first sample misses it, and the lab stalls.
         * Every peer is pinned now, so count their readers alone. */
        for (int t = 0; t < IVES_NTOPICS && all_ready; t++) {
            if (l->out[t].writer <= 0)
                continue;
            int ours = lab_pin_lab_readers(l, l->out[t].writer);
            if (ours < 0)
                return ives_err_set(err, "the readers matched on %s: %s", ives_topic_table[t].name,
                                    dds_strretcode(ours));
            int want = lab_readers_of((enum ives_topic)t);
            if (ours < want) {
                all_ready = false;
                len += (size_t)snprintf(missing + len, sizeof missing - len, "%s%s readers of the peers %d of %d",
                                        len ? ", " : "", ives_topic_table[t].name, ours, want);
                if (len >= sizeof missing)
                    len = sizeof missing - 1;
            }
        }
        if (all_ready)
            return lab_pin_handshake_done(l, err);
        if (ives_clock_s() > deadline)
            return ives_err_set(err, "start: after %g s still waiting for %s (is every service "
                                "running, with the same --run-id and domain?)", l->o.timeout_s, missing);
        dds_return_t rc = dds_waitset_wait(l->status_waitset, NULL, 0, LAB_TICK_NS);
        if (rc < 0)
            return ives_err_set(err, "dds_waitset_wait: %s", dds_strretcode(rc));
    }
}

static int key_cmp(uint32_t ra, int64_t ta, uint32_t rb, int64_t tb)
{
    if (ra != rb)
        return ra < rb ? -1 : 1;
    return ta < tb ? -1 : ta > tb ? 1 : 0;
}

void *lab_pool_get(struct lab_pool *p, size_t size)
{
    return p->len > 0 ? p->free[--p->len] : malloc(size);
}

void lab_pool_put(struct lab_pool *p, void *mem)
{
    if (!mem)
        return;
    void **f = ives_array_reserve(p->free, &p->cap, p->len + 1, sizeof *f, 16);
    if (!f) {
        free(mem);
        return;
    }
    p->free = f;
    p->free[p->len++] = mem;
}

void lab_pool_free(struct lab_pool *p)
{
    for (size_t i = 0; i < p->len; i++)
        free(p->free[i]);
    free(p->free);
    memset(p, 0, sizeof *p);
}

/* Takes one arrived sample into the queue. Returns 1 if one was taken, 0 if
 * none was there, -1 on error. */
/* One sample of t into its queue: IVES_RC_OK, IVES_RC_NONE when none is
 * waiting, or IVES_RC_ERROR. */
static ives_return_t lab_take_one(struct ives_lab *l, enum ives_topic t, struct ives_err *err)
{
    const struct ives_topic_info *ti = &ives_topic_table[t];
    struct lab_input *in = &l->in[t];
    void *idl = NULL;
    struct lab_header h;
    ives_return_t rc = lab_take(l, in->reader, t, &idl, &h, err);
    if (rc != IVES_RC_OK)
        return rc;
    lab_count_seq(in, h.seq);
    void *mem = lab_pool_get(&in->pool, ti->mem_size);
    if (!mem) {
        rc = ives_err_set(err, "out of memory");
        goto out_return_loan;
    }
    if (ti->to_mem(idl, mem, err) < 0) {
        lab_pool_put(&in->pool, mem);
        rc = ives_err_prefix(err, "%s sample of run %u at t = %.6f s from the %s: ", ti->name,
                             (unsigned)h.run_index, h.t_ns * 1e-9, lab_service_name(ti->publisher));
        goto out_return_loan;
    }
    if (ti->mem_t_ns(mem) != h.t_ns) {
        lab_pool_put(&in->pool, mem);
        rc = ives_err_set(err, "%s: inconsistent time stamp", ti->name);
        goto out_return_loan;
    }
    struct lab_item *q = ives_array_reserve(in->q, &in->q_cap, in->q_len + 1, sizeof *q, 16);
    if (!q) {
        lab_pool_put(&in->pool, mem);
        rc = ives_err_set(err, "out of memory");
        goto out_return_loan;
    }
    in->q = q;
    in->q[in->q_len++] = (struct lab_item){.run_index = h.run_index, .t_ns = h.t_ns, .meta = h.meta, .mem = mem};

out_return_loan:
    dds_return_loan(in->reader, &idl, 1);
    return rc;
}

int lab_writer_state(struct ives_lab *l, enum ives_topic t, bool *matched, bool *alive,
                     struct ives_err *err)
{
    dds_liveliness_changed_status_t ls;
    dds_subscription_matched_status_t sm;
    struct lab_input *in = &l->in[t];
    DDS_CHECK(dds_get_liveliness_changed_status(in->reader, &ls), "liveliness status");
    DDS_CHECK(dds_get_subscription_matched_status(in->reader, &sm), "matched status");
    /* the matched writers are sorted again only when they changed (reading
     * the status resets its changes; nothing else reads it after the
     * handshake) */
    if (!in->writers_sorted || sm.total_count_change != 0 || sm.current_count_change != 0) {
        in->writers_ours = lab_pin_matched_count(l, in->reader, &in->pins, (int)ives_topic_table[t].publisher,
                                                 ives_topic_table[t].name, &in->writers_foreign);
        in->writers_sorted = true;
    }
    *matched = sm.current_count > 0 && in->writers_ours > 0;
    /* an intruder's writer must not keep a dead publisher looking alive (one
     * that is there at all makes the run untrusted: ives_lab_foreign_writers) */
    *alive = (int)ls.alive_count > in->writers_foreign;
    return 0;
}

bool lab_publisher_hidden(const struct ives_lab *l, enum ives_topic t)
{
    return l->in[t].writers_foreign > 0;
}

int lab_hidden_publisher_err(const struct ives_lab *l, enum ives_topic t, struct ives_err *err)
{
    const struct ives_topic_info *ti = &ives_topic_table[t];
    int n = l->in[t].writers_foreign;
    return ives_err_set(err, "cannot tell whether the %s lives: %d foreign %s writer%s matched beside its own "
                        "(another program in the lab's domain and partition, logged above), and Cyclone DDS counts "
                        "the alive writers, not which; fewer have been alive than that for %g s",
                        lab_service_name(ti->publisher), n, ti->name, n == 1 ? " is" : "s are", LAB_DEAD_NS * 1e-9);
}

ives_return_t ives_lab_get(struct ives_lab *l, enum ives_topic t, uint32_t run_index, int64_t t_ns,
                 bool allow_missing, const void **sample, struct ives_lab_meta *meta, struct ives_err *err)
{
    const struct ives_topic_info *ti = &ives_topic_table[t];
    struct lab_input *in = &l->in[t];
    double deadline = -1.0, dead_since = -1.0;
    bool last_look = false;
    if (in->reader <= 0)
        return ives_err_set(err, "the %s does not read %s", lab_service_name(l->self), ti->name);
    l->run_index = run_index;
    l->t_ns = t_ns;
    if (lab_signalled())
        return IVES_RC_STOPPED;
    for (;;) {
        /* Drop what is older than the request; the front is then the answer,
         * a sample after it (one was lost), or nothing yet. */
        size_t drop = 0;
        while (drop < in->q_len && key_cmp(in->q[drop].run_index, in->q[drop].t_ns, run_index, t_ns) < 0)
            lab_pool_put(&in->pool, in->q[drop++].mem);
        if (drop) {
            memmove(in->q, in->q + drop, (size_t)(in->q_len - drop) * sizeof in->q[0]);
            in->q_len -= drop;
        }
        if (in->q_len > 0) {
            const struct lab_item *f = &in->q[0];
            if (f->run_index == run_index && f->t_ns == t_ns) {
                *sample = f->mem;
                if (meta)
                    *meta = f->meta;
                return 0;
            }
            if (allow_missing)
                return IVES_RC_MISSING;
            return ives_err_set(err, "%s of run %u at t = %.6f s is missing: the next sample from "
                                "the %s is for run %u at t = %.6f s", ti->name, (unsigned)run_index,
                                t_ns * 1e-9, lab_service_name(ti->publisher),
                                (unsigned)f->run_index, f->t_ns * 1e-9);
        }
        ives_return_t got = lab_take_one(l, t, err);
        if (got == IVES_RC_ERROR)
            return IVES_RC_ERROR;
        if (got == IVES_RC_OK) {
            /* The publisher is progressing, if on earlier stamps: --timeout
             * bounds a silent publisher, not the length of its runs. */
            deadline = -1.0;
            continue;
        }
        /* Nothing there: is anybody still going to send it? */
        if (lab_signalled())
            return IVES_RC_STOPPED;
        if (lab_poll_status(l, err) < 0)
            return lab_signal_follows() ? IVES_RC_STOPPED : -1;
        bool matched = false, alive = false;
        if (lab_writer_state(l, t, &matched, &alive, err) < 0)
            return -1;
        double now = ives_clock_s();
        if (!matched || !alive) {
            /* What a writer sent before it went may still be on its way: give
             * it one more tick and look again before giving up. */
            if (dead_since < 0)
                dead_since = now;
            if (!matched && last_look) {
                ives_err_set(err, "lost the %s: its %s writer is gone while the %s waits for run %u at t = %.6f s",
                             lab_service_name(ti->publisher), ti->name, lab_service_name(l->self),
                             (unsigned)run_index, t_ns * 1e-9);
                return lab_blame(err, ti->publisher);
            }
            if (now - dead_since > LAB_DEAD_NS * 1e-9 && matched && lab_publisher_hidden(l, t))
                return lab_hidden_publisher_err(l, t, err);
            if (now - dead_since > LAB_DEAD_NS * 1e-9) {
                ives_err_set(err, "lost the %s: its %s writer has not been alive for %g s (lease %g s) while the "
                             "%s waits for run %u at t = %.6f s", lab_service_name(ti->publisher), ti->name,
                             LAB_DEAD_NS * 1e-9, LAB_LEASE_NS * 1e-9, lab_service_name(l->self),
                             (unsigned)run_index, t_ns * 1e-9);
                return lab_blame(err, ti->publisher);
            }
            last_look = !matched;
        } else {
            dead_since = -1.0;
            last_look = false;
        }
        if (deadline < 0)
            deadline = now + l->o.timeout_s;
        else if (now > deadline) {
            ives_err_set(err, "timeout: no %s for run %u at t = %.6f s from the %s within %g s (its writer is "
                         "alive, and silent)", ti->name, (unsigned)run_index, t_ns * 1e-9,
                         lab_service_name(ti->publisher), l->o.timeout_s);
            return lab_blame(err, ti->publisher);
        }
        dds_return_t rc = dds_waitset_wait(in->waitset, NULL, 0, LAB_TICK_NS);
        if (rc < 0)
            return ives_err_set(err, "dds_waitset_wait: %s", dds_strretcode(rc));
    }
}

static void lab_read_header(enum ives_topic t, const void *idl_in, struct lab_header *h, uint64_t *hash)
{
    const struct ives_topic_info *ti = &ives_topic_table[t];
    const char *idl = idl_in;
    memcpy(&h->run_index, idl + ti->off_run_index, sizeof h->run_index);
    memcpy(&h->t_ns, idl + ti->off_t_ns, sizeof h->t_ns);
    memcpy(&h->seq, idl + ti->off_seq, sizeof h->seq);
    memcpy(hash, idl + ti->off_hash, sizeof *hash);
    struct ives_lab_meta *meta = &h->meta;
    memset(meta, 0, sizeof *meta);
    memcpy(&meta->wall_ns, idl + ti->off_wall_ns, sizeof meta->wall_ns);
    meta->ref_wall_ns = meta->ref_t_ns = meta->tau_real_ns = meta->act_latency_ns = -1;
    if (ti->off_ref_wall_ns != SIZE_MAX) {
        memcpy(&meta->ref_wall_ns, idl + ti->off_ref_wall_ns, sizeof meta->ref_wall_ns);
        memcpy(&meta->ref_t_ns, idl + ti->off_ref_t_ns, sizeof meta->ref_t_ns);
    }
    if (ti->off_tau_real_ns != SIZE_MAX) {
        memcpy(&meta->tau_real_ns, idl + ti->off_tau_real_ns, sizeof meta->tau_real_ns);
        memcpy(&meta->act_latency_ns, idl + ti->off_act_latency_ns, sizeof meta->act_latency_ns);
    }
}

ives_return_t lab_take(struct ives_lab *l, dds_entity_t reader, enum ives_topic t, void **loan,
                       struct lab_header *h, struct ives_err *err)
{
    for (;;) {
        void *ptrs[1] = {NULL};
        dds_sample_info_t info;
        dds_return_t n = dds_take(reader, ptrs, &info, 1, 1);
        if (n < 0)
            return ives_err_set(err, "taking %s: %s", t < IVES_NTOPICS ? ives_topic_table[t].name : "ives_run_stats",
                                dds_strretcode(n));
        if (n == 0)
            return IVES_RC_NONE;
        int64_t now = ives_mono_ns();
        const char *run_id = NULL;
        uint64_t hash = 0;
        if (info.valid_data && t < IVES_NTOPICS) {
            run_id = (const char *)ptrs[0] + ives_topic_table[t].off_run_id;
            lab_read_header(t, ptrs[0], h, &hash);
        } else if (info.valid_data) {
            const ives_RunStats *st = ptrs[0];
            run_id = st->run_id;
            memset(h, 0, sizeof *h);
            h->run_index = st->run_index;
            h->t_ns = st->t_ns;
            h->seq = st->seq;
            h->meta.wall_ns = st->wall_ns;
            hash = st->scenario_hash;
        }
        /* another run sharing the partition name: not ours */
        if (!run_id || strncmp(run_id, l->o.run_id, IVES_RUN_ID_MAX) != 0) {
            dds_return_loan(reader, ptrs, n);
            continue;
        }
        /* a writer of another process than the publisher's: dropped before
         * anything in it (hash, values) can be believed or blamed on a peer */
        bool believed;
        if (t < IVES_NTOPICS) {
            believed = lab_pin_writer(l, reader, &l->in[t].pins, (int)ives_topic_table[t].publisher,
                                      info.publication_handle, ives_topic_table[t].name) == 1;
        } else {
            const ives_RunStats *st = ptrs[0];
            int from = -1;
            for (int s = 0; s < IVES_NSERVICES; s++)
                if (strncmp(st->service, lab_service_name(s), sizeof st->service) == 0)
                    from = s;
            believed = lab_pin_writer(l, reader, &l->stats_pins, from, info.publication_handle,
                                      "ives_run_stats") == 1;
        }
        if (!believed) {
            dds_return_loan(reader, ptrs, n);
            continue;
        }
        h->meta.arrival_ns = h->meta.release_ns = now;
        if (hash != l->hash) {
            const char *from = t < IVES_NTOPICS ? lab_service_name(ives_topic_table[t].publisher)
                                                : ((const ives_RunStats *)ptrs[0])->service;
            ives_err_set(err, "%s sample of run %u at t = %.6f s comes from a %.15s with another scenario "
                         "(hash %016" PRIx64 ", ours %016" PRIx64 ")",
                         t < IVES_NTOPICS ? ives_topic_table[t].name : "ives_run_stats", (unsigned)h->run_index,
                         h->t_ns * 1e-9, from, hash, l->hash);
            dds_return_loan(reader, ptrs, n);
            return -1;
        }
        *loan = ptrs[0];
        return IVES_RC_OK;
    }
}

void ives_lab_distrust(const struct ives_lab_counts *k, int n, uint64_t forged, uint64_t foreign_writers,
                       bool realtime, char *why, size_t size)
{
    uint64_t foreign = forged, late = 0, lost = 0;
    for (int t = 0; t < n; t++) {
        foreign += k[t].foreign;
        late += k[t].late;
        lost += k[t].lost;
    }
    why[0] = '\0';
    if (foreign || foreign_writers)
        snprintf(why, size, "foreign writers were in the lab: %llu met, %llu samples or statuses from them dropped "
                 "(another program in the lab's domain and partition: see the foreign counts and the services' "
                 "logs)", (unsigned long long)foreign_writers, (unsigned long long)foreign);
    else if ((late || lost) && !realtime)
        snprintf(why, size, "in lockstep %llu samples were lost and %llu came late (at or before a sequence "
                 "number already seen)", (unsigned long long)lost, (unsigned long long)late);
}

void lab_count_seq(struct lab_input *in, uint64_t seq)
{
    uint64_t gap;
    in->counts.received++;
    if (ives_seq_take(&in->seq, seq, &gap))
        in->counts.lost += gap;
    else
        in->counts.late++;
}

ives_return_t ives_lab_put(struct ives_lab *l, enum ives_topic t, uint32_t run_index, const void *sample,
                 const struct ives_lab_meta *meta, struct ives_err *err)
{
    const struct ives_topic_info *ti = &ives_topic_table[t];
    struct lab_output *o = &l->out[t];
    if (o->writer <= 0)
        return ives_err_set(err, "the %s does not write %s", lab_service_name(l->self), ti->name);
    ti->to_idl(sample, o->idl, o->scratch);
    char *idl = o->idl;
    int64_t t_ns = ti->mem_t_ns(sample);
    uint64_t seq = o->seq++;
    strncpy(idl + ti->off_run_id, l->o.run_id, IVES_RUN_ID_MAX);
    memcpy(idl + ti->off_run_index, &run_index, sizeof run_index);
    memcpy(idl + ti->off_t_ns, &t_ns, sizeof t_ns);
    memcpy(idl + ti->off_seq, &seq, sizeof seq);
    memcpy(idl + ti->off_hash, &l->hash, sizeof l->hash);
    int64_t wall = meta && meta->wall_ns > 0 ? meta->wall_ns : ives_mono_ns();
    memcpy(idl + ti->off_wall_ns, &wall, sizeof wall);
    if (ti->off_ref_wall_ns != SIZE_MAX) {
        int64_t rw = meta ? meta->ref_wall_ns : -1, rt = meta ? meta->ref_t_ns : -1;
        memcpy(idl + ti->off_ref_wall_ns, &rw, sizeof rw);
        memcpy(idl + ti->off_ref_t_ns, &rt, sizeof rt);
    }
    if (ti->off_tau_real_ns != SIZE_MAX) {
        int64_t tau = meta ? meta->tau_real_ns : -1, act = meta ? meta->act_latency_ns : -1;
        memcpy(idl + ti->off_tau_real_ns, &tau, sizeof tau);
        memcpy(idl + ti->off_act_latency_ns, &act, sizeof act);
    }
    dds_return_t rc = dds_write(o->writer, idl);
    if (rc < 0)
        return ives_err_set(err, "writing %s of run %u at t = %.6f s: %s", ti->name, (unsigned)run_index,
                            t_ns * 1e-9, dds_strretcode(rc));
    return 0;
}

void ives_lab_counts(struct ives_lab *l, enum ives_topic t, struct ives_lab_counts *c)
{
    *c = l->in[t].counts;
    c->foreign = lab_pin_foreign(l, &l->in[t].pins);
}

void ives_lab_close(struct ives_lab *l, enum ives_lab_end end, const struct ives_err *failure)
{
    if (!l)
        return;
    static const ives_ServiceState states[] = {
        [IVES_LAB_END_DONE] = ives_SERVICE_DONE,
        [IVES_LAB_END_FAILED] = ives_SERVICE_FAILED,
        [IVES_LAB_END_STOPPED] = ives_SERVICE_STOPPED,
    };
    struct ives_err err;
    (void)lab_status_put(l, states[end], 0, failure ? failure->msg : NULL,
                         failure && failure->culprit > 0 ? failure->culprit - 1 : -1, &err);
    /* Deleting a writer drops what its readers have not acknowledged (after
     * Cyclone's 1 s linger): wait for the acknowledgements first, as long as
     * a process may be late (--timeout) after a complete run; after a failure
     * or a signal, up to 1 s for the status only, as a reader may be gone. */
    if (end == IVES_LAB_END_DONE) {
        dds_duration_t wait = (dds_duration_t)(l->o.timeout_s * 1e9);
        for (int t = 0; t < IVES_NTOPICS; t++)
            if (l->out[t].writer > 0)
                (void)dds_wait_for_acks(l->out[t].writer, wait);
        if (l->stats_writer > 0)
            (void)dds_wait_for_acks(l->stats_writer, wait);
        (void)dds_wait_for_acks(l->status_writer, wait);
    } else {
        /* the data no longer matter, only the reason */
        (void)dds_wait_for_acks(l->status_writer, DDS_SECS(1));
    }
    lab_guard_unregister(l->guard);
    if (l->rt_ops)
        l->rt_ops->stop(l);
    /* One delete frees the whole entity tree. */
    dds_delete(l->participant);
    lab_free_memory(l);
}
