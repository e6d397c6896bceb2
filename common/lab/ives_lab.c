/*
 * ives_lab: the lab's DDS node: its options, its participant and entities
 * (one participant per service; deleting it frees everything), the start
 * line and the end (docs/architecture.md, "Lockstep over DDS";
 * docs/topics.md for the QoS). The signals are ives_lab_signals.c, the
 * status and handshake ives_lab_status.c, the samples and the lockstep get
 * ives_lab_samples.c, the table of who talks to whom ives_lab_table.c.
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
    "  --timeout S   longest wait for the start or for any one input, s (default 60)\n"
    "  --external S,...  these services are not the lab's own programs: they write their topics\n"
    "                only, and the recorder reads those topics themselves (docs/protocol.md)\n"
    "  --observers N  the start waits for N participants outside the lab that read the data\n"
    "                topics, so that they miss nothing (docs/protocol.md)\n";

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
    if (strcmp(a, "--run-id") != 0 && strcmp(a, "--domain") != 0 && strcmp(a, "--timeout") != 0 &&
        strcmp(a, "--external") != 0 && strcmp(a, "--observers") != 0)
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
    } else if (strcmp(a, "--external") == 0) {
        o->external = 0;
        for (const char *p = v; *p;) {
            size_t n = strcspn(p, ",");
            int found = -1;
            for (int s = 0; s < IVES_NSERVICES; s++)
                if (s != IVES_S_RECORDER && strlen(lab_service_name((enum ives_service)s)) == n &&
                    strncmp(p, lab_service_name((enum ives_service)s), n) == 0)
                    found = s;
            if (found < 0 || (o->external & BIT(found)))
                return ives_err_set(err, "--external %s: expected distinct services of road, srm, tire, controller "
                                    "and plant, separated by commas", v);
            o->external |= BIT(found);
            p += n + (p[n] == ',');
            if (p[-1] == ',' && !*p)
                return ives_err_set(err, "--external %s: a comma at the end", v);
        }
        if (!o->external)
            return ives_err_set(err, "--external: expected at least one service");
    } else if (strcmp(a, "--observers") == 0) {
        long n = strtol(v, &end, 10);
        if (!end || *end || end == v || n < 0 || n > LAB_OBSERVERS_MAX)
            return ives_err_set(err, "--observers %s: expected an integer from 0 to %d", v, LAB_OBSERVERS_MAX);
        o->observers = (int)n;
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
        if (lab_clock_create(l, err) < 0) {
            dds_delete_qos(dq);
            return -1;
        }
    }
    for (int t = 0; t < IVES_NTOPICS; t++) {
        const struct ives_topic_info *ti = &ives_topic_table[t];
        bool r = ives_service_reads(l->self, (enum ives_topic)t);
        bool w = ives_service_writes(l->self, (enum ives_topic)t);
        if (!r && !w)
            continue;
        /* the recorder reads the copy only; a publisher writes both */
        const bool copies = r && lab_reads_copy(l->o.external, l->self, (enum ives_topic)t);
        const bool copy_out = w && lab_copy_readers_of(l->o.external, (enum ives_topic)t) > 0;
        dds_entity_t topic = 0, copy_topic = 0;
        if (!copies)
            topic = dds_create_topic(l->participant, ti->desc, ti->name, dq, NULL);
        if (topic >= 0 && (copies || copy_out))
            copy_topic = dds_create_topic(l->participant, ti->copy_desc, ti->copy_name, dq, NULL);
        if (topic < 0 || copy_topic < 0) {
            dds_delete_qos(dq);
            return ives_err_set(err, "dds_create_topic %s: %s", topic < 0 ? ti->name : ti->copy_name,
                                dds_strretcode(topic < 0 ? topic : copy_topic));
        }
        if (copy_out) {
            l->out[t].copy_writer = dds_create_writer(l->publisher, copy_topic, dq, NULL);
            if (l->out[t].copy_writer < 0) {
                dds_delete_qos(dq);
                return ives_err_set(err, "dds_create_writer %s: %s", ti->copy_name,
                                    dds_strretcode(l->out[t].copy_writer));
            }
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
            in->copies = copies;
            in->reader = dds_create_reader(l->subscriber, copies ? copy_topic : topic, dq, NULL);
            if (in->reader < 0) {
                dds_delete_qos(dq);
                return ives_err_set(err, "dds_create_reader %s: %s", copies ? ti->copy_name : ti->name,
                                    dds_strretcode(in->reader));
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
    return lab_reads_copies(l->self) ? lab_pin_watch_start(l, err) : 0;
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
        lab_copy_free(&l->out[t]);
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
        const bool reads = ives_service_reads(l->self, (enum ives_topic)t);
        char *dst = reads ? in : ives_service_writes(l->self, (enum ives_topic)t) ? outs : NULL;
        if (!dst)
            continue;
        size_t n = strlen(dst);
        snprintf(dst + n, 256 - n, "%s%s", n ? ", " : "",
                 reads ? lab_input_topic_name(l->o.external, l->self, (enum ives_topic)t) : ives_topic_table[t].name);
    }
    char domain[32];
    if (l->o.domain < 0)
        snprintf(domain, sizeof domain, "default");
    else
        snprintf(domain, sizeof domain, "%d", l->o.domain);
    fprintf(out, "ives-%s: run %s, domain %s, pid %ld, scenario_hash %016" PRIx64 ": %s; reads %s; writes %s\n",
            lab_service_name(l->self), l->o.run_id, domain, (long)getpid(), l->hash, rate,
            in[0] ? in : "-", outs[0] ? outs : "-");
    fflush(out);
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
        for (int t = 0; t < IVES_NTOPICS; t++) {
            if (l->out[t].writer > 0)
                (void)dds_wait_for_acks(l->out[t].writer, wait);
            if (l->out[t].copy_writer > 0)
                (void)dds_wait_for_acks(l->out[t].copy_writer, wait);
        }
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
    for (int t = 0; t < IVES_NTOPICS; t++)
        lab_copy_release(l, (enum ives_topic)t);
    /* One delete frees the whole entity tree. */
    dds_delete(l->participant);
    lab_free_memory(l);
}
