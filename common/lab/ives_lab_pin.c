/*
 * ives_lab_pin: which writers a lab process believes (docs/reliability.md,
 * "Pinned writers").
 *
 * At the start handshake every process pins each peer service to the DDS
 * participant whose status first spoke for it: its GUID, and the process id
 * and host that Cyclone DDS announces with every participant (the __Pid and
 * __Hostname properties of its QoS). From then on a sample is believed only
 * when its writer belongs to the participant of the service that publishes
 * the topic; any other writer is "foreign": its samples are dropped and
 * counted, and it is logged once, with its GUID and host, so that a program
 * that joins the domain can neither feed the lab nor make it blame a real
 * peer. This holds with or without DDS Security, which keeps such a program
 * out of the domain altogether.
 *
 * In real time the receive thread judges samples while the main thread
 * looks at liveliness: one lock (pin_lock) guards the caches.
 */
#include <limits.h>
#include <inttypes.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "ives.h"
#include "ives_lab_node.h"
#include "ives_lab_topics.h"

void lab_pin_guid_str(const dds_guid_t *g, char out[LAB_GUID_STR])
{
    const unsigned char *v = (const unsigned char *)g->v;
    snprintf(out, LAB_GUID_STR, "%02x%02x%02x%02x:%02x%02x%02x%02x:%02x%02x%02x%02x:%02x%02x%02x%02x", v[0],
             v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11], v[12], v[13], v[14], v[15]);
}

/* The host and process id a participant announced (Cyclone's __Hostname
 * and __Pid); "unknown" and -1 when it announced none. */
void lab_pin_participant_info(struct ives_lab *l, const dds_guid_t *guid, char *host, size_t host_size, int *pid)
{
    snprintf(host, host_size, "unknown");
    *pid = -1;
    if (l->pp_reader == 0)
        l->pp_reader = dds_create_reader(l->participant, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, NULL, NULL);
    if (l->pp_reader < 0)
        return;
    void *ptrs[32] = {NULL};
    dds_sample_info_t info[32];
    dds_return_t n = dds_read(l->pp_reader, ptrs, info, 32, 32);
    for (dds_return_t i = 0; i < n; i++) {
        const dds_builtintopic_participant_t *p = ptrs[i];
        if (!info[i].valid_data || memcmp(p->key.v, guid->v, sizeof guid->v) != 0)
            continue;
        char *value = NULL;
        if (dds_qget_prop(p->qos, "__Hostname", &value) && value)
            snprintf(host, host_size, "%s", value);
        dds_free(value);
        value = NULL;
        if (dds_qget_prop(p->qos, "__Pid", &value) && value) {
            /* another process's word: a pid, or nothing */
            char *end = NULL;
            long v = strtol(value, &end, 10);
            *pid = end != value && *end == '\0' && v > 0 && v <= INT_MAX ? (int)v : 0;
        }
        dds_free(value);
    }
    if (n > 0)
        dds_return_loan(l->pp_reader, ptrs, n);
}

/* The participant of the writer behind handle h, as reader matched it;
 * false when it is no longer matched. */
static bool lab_pin_writer_participant(dds_entity_t reader, dds_instance_handle_t h, dds_guid_t *guid)
{
    dds_builtintopic_endpoint_t *ep = dds_get_matched_publication_data(reader, h);
    if (!ep)
        return false;
    *guid = ep->participant_key;
    dds_builtintopic_free_endpoint(ep);
    return true;
}

static bool lab_pin_same(const dds_guid_t *a, const dds_guid_t *b)
{
    return memcmp(a->v, b->v, sizeof a->v) == 0;
}

/* Whether participant g is the one service s was pinned to. */
static bool lab_pin_is_service(const struct ives_lab *l, int s, const dds_guid_t *g)
{
    return s >= 0 && s < IVES_NSERVICES && l->peer_pin[s].pinned && lab_pin_same(g, &l->peer_pin[s].guid);
}

/* Whether handle h belongs to the pinned participant of service s; *known:
 * whether its participant could be found at all (g: that participant). */
static bool lab_pin_belongs(struct ives_lab *l, dds_entity_t reader, dds_instance_handle_t h, int s,
                            dds_guid_t *g, bool *known)
{
    *known = lab_pin_writer_participant(reader, h, g);
    return *known && lab_pin_is_service(l, s, g);
}

bool lab_pin_writer_is(struct ives_lab *l, dds_entity_t reader, dds_instance_handle_t h, enum ives_service s)
{
    dds_guid_t g;
    bool known;
    return lab_pin_belongs(l, reader, h, (int)s, &g, &known);
}

static struct lab_writer_seen *lab_pin_find(struct lab_pin_cache *c, dds_instance_handle_t h)
{
    for (int i = 0; i < c->n; i++)
        if (c->w[i].handle == h)
            return &c->w[i];
    return NULL;
}

/* Room for one more writer in c: made, when c is full, by forgetting the
 * writers reader no longer matches (their counts stay). */
static bool lab_pin_room(dds_entity_t reader, struct lab_pin_cache *c)
{
    if (c->n < LAB_PIN_WRITERS)
        return true;
    dds_instance_handle_t hs[LAB_PIN_WRITERS];
    dds_return_t n = dds_get_matched_publications(reader, hs, LAB_PIN_WRITERS);
    int kept = 0;
    for (int i = 0; i < c->n; i++) {
        bool matched = false;
        for (dds_return_t j = 0; j < n && j < LAB_PIN_WRITERS; j++)
            matched |= hs[j] == c->w[i].handle;
        if (matched)
            c->w[kept++] = c->w[i];
    }
    c->n = kept;
    return c->n < LAB_PIN_WRITERS;
}

/* Remembers writer h, a foreign one counted as met; NULL when LAB_PIN_WRITERS
 * writers are matched at once. */
static struct lab_writer_seen *lab_pin_remember(dds_entity_t reader, struct lab_pin_cache *c,
                                                dds_instance_handle_t h, bool foreign)
{
    if (!lab_pin_room(reader, c)) {
        c->foreign_writers += foreign && !c->overflow_logged; /* the first of those it cannot hold */
        return NULL;
    }
    c->foreign_writers += foreign;
    c->w[c->n] = (struct lab_writer_seen){.handle = h, .foreign = foreign, .logged = false};
    return &c->w[c->n++];
}

/* The one line of a foreign writer (w NULL: the cache is full, and the
 * line is printed once for all the writers it cannot hold). */
static void lab_pin_log_foreign(struct ives_lab *l, dds_entity_t reader, struct lab_pin_cache *c,
                                struct lab_writer_seen *w, dds_instance_handle_t h, int s, const char *what)
{
    if (w ? w->logged : c->overflow_logged)
        return;
    dds_guid_t g;
    char gs[LAB_GUID_STR] = "unknown (no longer matched)", host[64] = "unknown";
    int pid = -1;
    if (lab_pin_writer_participant(reader, h, &g)) {
        lab_pin_guid_str(&g, gs);
        lab_pin_participant_info(l, &g, host, sizeof host, &pid);
    }
    fprintf(l->o.log, "ives-%s: dropping %s from a foreign writer: participant %s on host %s (pid %d), "
            "not the %s's pinned at the start; it is counted as foreign%s\n",
            lab_service_name(l->self), what, gs, host, pid,
            s >= 0 && s < IVES_NSERVICES ? lab_service_name((enum ives_service)s) : "lab",
            !w ? "; more writers are matched than can be told apart: no further foreign writer is logged"
            : c == &l->status_pins ? ", and its statuses are ignored (the first one logged)"
                                   : ", and its further samples are dropped silently");
    if (w)
        w->logged = true;
    else
        c->overflow_logged = true;
}

static int lab_pin_writer_locked(struct ives_lab *l, dds_entity_t reader, struct lab_pin_cache *c, int s,
                                 dds_instance_handle_t h, const char *what)
{
    struct lab_writer_seen *w = lab_pin_find(c, h);
    /* A lab writer of the statistics, sorted while it was matched: its
     * participant is judged here, as its last sample may be taken after its
     * process has left and its match data is gone. */
    if (w && w->lab) {
        if (lab_pin_is_service(l, s, &w->participant))
            return 1;
        c->foreign++;
        lab_pin_log_foreign(l, reader, c, w, h, s, what);
        return 0;
    }
    if (w && !w->foreign)
        return 1;
    if (!w) {
        dds_guid_t g;
        bool known;
        bool ours = lab_pin_belongs(l, reader, h, s, &g, &known);
        w = lab_pin_remember(reader, c, h, !ours);
        if (ours)
            return 1;
    }
    c->foreign++;
    lab_pin_log_foreign(l, reader, c, w, h, s, what);
    return 0;
}

int lab_pin_writer(struct ives_lab *l, dds_entity_t reader, struct lab_pin_cache *c, int s,
                   dds_instance_handle_t h, const char *what)
{
    pthread_mutex_lock(&l->pin_lock);
    int rc = lab_pin_writer_locked(l, reader, c, s, h, what);
    pthread_mutex_unlock(&l->pin_lock);
    return rc;
}

/* Sorts reader's matched writers into c, believed or foreign (a foreign
 * writer met here, silent so far, is counted and logged all the same: its
 * liveliness alone can make a live publisher look dead); their handles in
 * hs (LAB_PIN_WRITERS), and how many. */
static int lab_pin_classify_locked(struct ives_lab *l, dds_entity_t reader, struct lab_pin_cache *c, int s,
                                   const char *what, dds_instance_handle_t *hs)
{
    dds_return_t n = dds_get_matched_publications(reader, hs, LAB_PIN_WRITERS);
    if (n > LAB_PIN_WRITERS)
        n = LAB_PIN_WRITERS;
    for (dds_return_t i = 0; i < n; i++) {
        if (lab_pin_find(c, hs[i]))
            continue;
        dds_guid_t g;
        bool known;
        bool ours = lab_pin_belongs(l, reader, hs[i], s, &g, &known);
        if (!known)
            continue; /* no longer matched */
        struct lab_writer_seen *w = lab_pin_remember(reader, c, hs[i], !ours);
        if (!ours)
            lab_pin_log_foreign(l, reader, c, w, hs[i], s, what);
    }
    return n < 0 ? 0 : (int)n;
}

int lab_pin_matched_count(struct ives_lab *l, dds_entity_t reader, struct lab_pin_cache *c, int s,
                          const char *what, int *foreign)
{
    pthread_mutex_lock(&l->pin_lock);
    dds_instance_handle_t hs[LAB_PIN_WRITERS];
    int n = lab_pin_classify_locked(l, reader, c, s, what, hs);
    int ours = 0;
    *foreign = 0;
    for (int i = 0; i < n; i++) {
        const struct lab_writer_seen *w = lab_pin_find(c, hs[i]);
        if (w && !w->foreign)
            ours++;
        else
            (*foreign)++;
    }
    pthread_mutex_unlock(&l->pin_lock);
    return ours;
}

/* Whether participant g is this process's or a peer's pinned at the handshake. */
bool lab_pin_of_lab(const struct ives_lab *l, const dds_guid_t *g)
{
    if (lab_pin_same(g, &l->self_guid))
        return true;
    for (int s = 0; s < IVES_NSERVICES; s++)
        if (l->peer_pin[s].pinned && lab_pin_same(g, &l->peer_pin[s].guid))
            return true;
    return false;
}

/* The status and run-statistics readers' counterpart of
 * lab_pin_classify_locked: every process writes the status, so a writer is
 * foreign when its participant is none of the lab's. The lab's own are
 * remembered with their participant: which service a sample of theirs may
 * speak for is judged on the sample (lab_pin_status, lab_pin_writer), also
 * when it is taken after its writer has left. */
static dds_return_t lab_pin_sort_lab_locked(struct ives_lab *l, dds_entity_t reader, struct lab_pin_cache *c,
                                            const char *what)
{
    if (reader <= 0 || !l->handshake_done)
        return 0;
    dds_instance_handle_t hs[LAB_PIN_WRITERS];
    dds_return_t n = dds_get_matched_publications(reader, hs, LAB_PIN_WRITERS);
    for (dds_return_t i = 0; i < n && i < LAB_PIN_WRITERS; i++) {
        dds_guid_t g;
        if (lab_pin_find(c, hs[i]) || !lab_pin_writer_participant(reader, hs[i], &g))
            continue;
        bool ours = lab_pin_of_lab(l, &g);
        struct lab_writer_seen *w = lab_pin_remember(reader, c, hs[i], !ours);
        if (w && ours) {
            w->lab = true;
            w->participant = g;
        } else if (!ours) {
            lab_pin_log_foreign(l, reader, c, w, hs[i], -1, what);
        }
    }
    return n < 0 ? n : 0;
}

int lab_pin_sort_lab_writers(struct ives_lab *l, bool changed_only, struct ives_err *err)
{
    const struct {
        dds_entity_t reader;
        struct lab_pin_cache *c;
        const char *what;
    } rs[] = {{l->status_reader, &l->status_pins, "ives_status"}, {l->stats_reader, &l->stats_pins, "ives_run_stats"}};
    for (size_t i = 0; i < sizeof rs / sizeof rs[0]; i++) {
        if (rs[i].reader <= 0)
            continue;
        if (changed_only) {
            /* reading it resets its changes: after the handshake nothing else reads it */
            dds_subscription_matched_status_t sm;
            DDS_CHECK(dds_get_subscription_matched_status(rs[i].reader, &sm), "matched status");
            if (sm.total_count_change == 0 && sm.current_count_change == 0)
                continue;
        }
        pthread_mutex_lock(&l->pin_lock);
        dds_return_t rc = lab_pin_sort_lab_locked(l, rs[i].reader, rs[i].c, rs[i].what);
        pthread_mutex_unlock(&l->pin_lock);
        if (rc < 0)
            return ives_err_set(err, "the writers matched on %s: %s", rs[i].what, dds_strretcode(rc));
    }
    return 0;
}

int lab_pin_lab_readers(struct ives_lab *l, dds_entity_t writer)
{
    /* room for the lab's readers of any topic and many a foreign one: beyond
     * it, some of the lab's may go uncounted, which only delays the start */
    dds_instance_handle_t hs[4 * LAB_PIN_WRITERS];
    const dds_return_t cap = (dds_return_t)(sizeof hs / sizeof hs[0]);
    dds_return_t n = dds_get_matched_subscriptions(writer, hs, (size_t)cap);
    if (n < 0)
        return (int)n;
    int ours = 0;
    pthread_mutex_lock(&l->pin_lock);
    for (dds_return_t i = 0; i < n && i < cap; i++) {
        dds_builtintopic_endpoint_t *ep = dds_get_matched_subscription_data(writer, hs[i]);
        if (!ep)
            continue; /* no longer matched */
        ours += lab_pin_of_lab(l, &ep->participant_key);
        dds_builtintopic_free_endpoint(ep);
    }
    pthread_mutex_unlock(&l->pin_lock);
    return ours;
}

static int lab_pin_status_locked(struct ives_lab *l, int s, dds_instance_handle_t h, int claimed_pid, int state,
                                 struct ives_err *err)
{
    struct lab_peer_pin *p = &l->peer_pin[s];
    if (p->pinned && p->status_writer == h)
        return 1;
    /* a writer whose forged status was logged: no lookups for a flood of it */
    struct lab_writer_seen *seen = lab_pin_find(&l->status_pins, h);
    if (seen && seen->status_logged) {
        l->status_pins.foreign++;
        return 0;
    }
    dds_guid_t g;
    bool known = lab_pin_writer_participant(l->status_reader, h, &g);
    if (!known && seen && seen->lab) {
        g = seen->participant; /* sorted while it was matched */
        known = true;
    }
    char gs[LAB_GUID_STR] = "unknown (no longer matched)", host[64] = "unknown";
    int pid = -1;
    if (known) {
        lab_pin_guid_str(&g, gs);
        lab_pin_participant_info(l, &g, host, sizeof host, &pid);
    }
    /* A status whose declared process id is not its participant's own is
     * a lie, before the handshake as after it. */
    bool honest = known && (pid < 0 || pid == claimed_pid);
    if (!p->pinned && !l->handshake_done && honest) {
        p->pinned = true;
        p->guid = g;
        p->status_writer = h;
        p->pid = pid >= 0 ? pid : claimed_pid;
        snprintf(p->host, sizeof p->host, "%s", host);
        snprintf(p->guid_str, sizeof p->guid_str, "%s", gs);
        return 1;
    }
    if (p->pinned && known && lab_pin_same(&g, &p->guid)) {
        p->status_writer = h; /* the same process, another writer: believe it */
        return 1;
    }
    if (!l->handshake_done && p->pinned && honest)
        return ives_err_set(err, "two processes claim to be the %s: pid %d on host %s (participant %s), and "
                            "pid %d on host %s (participant %s): another program uses this lab's domain and run "
                            "id (start the lab with a run id of its own, or secure it: docs/security.md)",
                            lab_service_name((enum ives_service)s), p->pid, p->host, p->guid_str, pid, host, gs);
    struct lab_writer_seen *w = seen ? seen : lab_pin_remember(l->status_reader, &l->status_pins, h, true);
    if (w ? !w->status_logged : !l->status_pins.overflow_logged)
        fprintf(l->o.log, "ives-%s: ignoring a forged status (state %d) that claims to be the %s (pid %d): it comes "
                "from participant %s on host %s (pid %d), not the %s's%s\n", lab_service_name(l->self), state,
                lab_service_name((enum ives_service)s), claimed_pid, gs, host, pid,
                lab_service_name((enum ives_service)s), p->pinned ? " pinned at the start" : "");
    if (w)
        w->logged = w->status_logged = true;
    else
        l->status_pins.overflow_logged = true;
    l->status_pins.foreign++;
    return 0;
}

int lab_pin_status(struct ives_lab *l, int s, dds_instance_handle_t h, int claimed_pid, int state,
                   struct ives_err *err)
{
    pthread_mutex_lock(&l->pin_lock);
    int rc = lab_pin_status_locked(l, s, h, claimed_pid, state, err);
    pthread_mutex_unlock(&l->pin_lock);
    return rc;
}

int lab_pin_handshake_done(struct ives_lab *l, struct ives_err *err)
{
    pthread_mutex_lock(&l->pin_lock);
    l->handshake_done = true;
    dds_instance_handle_t hs[LAB_PIN_WRITERS];
    char line[1024];
    size_t len = 0;
    for (int s = 0; s < IVES_NSERVICES && len < sizeof line; s++)
        if (l->peer_pin[s].pinned)
            len += (size_t)snprintf(line + len, sizeof line - len, "%s%s pid %d on %s (%s)", len ? ", " : "",
                                    lab_service_name((enum ives_service)s), l->peer_pin[s].pid,
                                    l->peer_pin[s].host, l->peer_pin[s].guid_str);
    fprintf(l->o.log, "ives-%s: peers pinned: %s\n", lab_service_name(l->self), line);
    for (int t = 0; t < IVES_NTOPICS; t++)
        if (l->in[t].reader > 0)
            (void)lab_pin_classify_locked(l, l->in[t].reader, &l->in[t].pins,
                                          (int)ives_topic_publisher((enum ives_topic)t),
                                          lab_input_topic_name(l->o.external, l->self, (enum ives_topic)t), hs);
    pthread_mutex_unlock(&l->pin_lock);
    return lab_pin_sort_lab_writers(l, false, err);
}

/* The watch ------------------------------------------------------------ */

/* Whether partition QoS q names the lab run's partition. */
bool lab_pin_in_partition(const struct ives_lab *l, const dds_qos_t *q)
{
    uint32_t n = 0;
    char **ps = NULL;
    bool in = false;
    if (!dds_qget_partition(q, &n, &ps))
        return false;
    for (uint32_t i = 0; i < n; i++) {
        in = in || strcmp(ps[i], l->o.run_id) == 0;
        dds_free(ps[i]);
    }
    dds_free(ps);
    return in;
}

/* Every writer announced on a topic the recorder reads as a copy, in the
 * lab's partition, remembered to be judged (in Cyclone's discovery thread). */
static void lab_pin_watch_on_data(dds_entity_t reader, void *arg)
{
    struct ives_lab *l = arg;
    for (;;) {
        void *ptrs[16] = {NULL};
        dds_sample_info_t info[16];
        dds_return_t n = dds_take(reader, ptrs, info, 16, 16);
        if (n <= 0)
            return;
        pthread_mutex_lock(&l->pin_lock);
        for (dds_return_t i = 0; i < n; i++) {
            const dds_builtintopic_endpoint_t *ep = ptrs[i];
            if (!info[i].valid_data || !ep->topic_name || !lab_pin_in_partition(l, ep->qos))
                continue;
            int t = -1;
            for (int k = 0; k < IVES_NTOPICS; k++)
                if (l->in[k].copies && strcmp(ep->topic_name, ives_topic_table[k].name) == 0)
                    t = k;
            bool known = false;
            for (int k = 0; k < l->watch.n && !known; k++)
                known = lab_pin_same(&l->watch.w[k].writer, &ep->key);
            if (t < 0 || known)
                continue;
            if (l->watch.n == LAB_WATCH_MAX) {
                l->watch.overflow = true;
                continue;
            }
            l->watch.w[l->watch.n].writer = ep->key;
            l->watch.w[l->watch.n].participant = ep->participant_key;
            l->watch.w[l->watch.n].topic = t;
            l->watch.w[l->watch.n].judged = l->watch.w[l->watch.n].foreign = false;
            l->watch.n++;
        }
        pthread_mutex_unlock(&l->pin_lock);
        dds_return_loan(reader, ptrs, n);
    }
}

int lab_pin_watch_start(struct ives_lab *l, struct ives_err *err)
{
    dds_listener_t *ls = dds_create_listener(l);
    if (!ls)
        return ives_err_set(err, "out of memory");
    dds_lset_data_available(ls, lab_pin_watch_on_data);
    l->watch.reader = dds_create_reader(l->participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, NULL, ls);
    dds_delete_listener(ls);
    DDS_CHECK(l->watch.reader, "dds_create_reader DCPSPublication");
    /* what was discovered before the listener: it calls no listener */
    lab_pin_watch_on_data(l->watch.reader, l);
    return 0;
}

/* The writers watched on topic t that are not its publisher's pinned
 * participant's, each logged once when first judged (after the handshake;
 * before it none is judged). Under pin_lock. */
static uint64_t lab_pin_watch_foreign_locked(struct ives_lab *l, enum ives_topic t)
{
    uint64_t n = 0;
    const int s = (int)ives_topic_publisher(t);
    for (int k = 0; k < l->watch.n; k++) {
        if (l->watch.w[k].topic != (int)t)
            continue;
        if (!l->watch.w[k].judged && l->handshake_done) {
            l->watch.w[k].judged = true;
            l->watch.w[k].foreign = !lab_pin_is_service(l, s, &l->watch.w[k].participant);
            if (l->watch.w[k].foreign) {
                char gs[LAB_GUID_STR], host[64];
                int pid;
                lab_pin_guid_str(&l->watch.w[k].participant, gs);
                lab_pin_participant_info(l, &l->watch.w[k].participant, host, sizeof host, &pid);
                fprintf(l->o.log, "ives-%s: a foreign writer on %s: participant %s on host %s (pid %d), not the "
                        "%s's pinned at the start; the recorder reads the topic's copy, so it cannot count that "
                        "writer's samples, but it counts the writer as foreign\n", lab_service_name(l->self),
                        ives_topic_table[t].name, gs, host, pid, lab_service_name((enum ives_service)s));
            }
        }
        n += l->watch.w[k].foreign;
    }
    if (l->watch.overflow && !l->watch.overflow_logged) {
        l->watch.overflow_logged = true;
        fprintf(l->o.log, "ives-%s: more than %d writers were announced on the lab's data topics: the rest cannot "
                "be told apart, and count as one foreign writer\n", lab_service_name(l->self), LAB_WATCH_MAX);
    }
    return n;
}

uint64_t lab_pin_watch_foreign(struct ives_lab *l, enum ives_topic t)
{
    pthread_mutex_lock(&l->pin_lock);
    uint64_t n = lab_pin_watch_foreign_locked(l, t);
    pthread_mutex_unlock(&l->pin_lock);
    return n;
}

uint64_t ives_lab_forged_statuses(struct ives_lab *l)
{
    pthread_mutex_lock(&l->pin_lock);
    uint64_t n = l->status_pins.foreign + l->stats_pins.foreign;
    pthread_mutex_unlock(&l->pin_lock);
    return n;
}

uint64_t ives_lab_foreign_writers(struct ives_lab *l)
{
    pthread_mutex_lock(&l->pin_lock);
    dds_instance_handle_t hs[LAB_PIN_WRITERS];
    /* A foreign writer that sent no status, or whose status is not taken
     * yet, is only matched: look at the matched writers here too, not only
     * at what was received. A reader that cannot be looked at cannot vouch
     * for the run. */
    uint64_t unsorted = 0;
    if (lab_pin_sort_lab_locked(l, l->status_reader, &l->status_pins, "ives_status") < 0 ||
        lab_pin_sort_lab_locked(l, l->stats_reader, &l->stats_pins, "ives_run_stats") < 0) {
        fprintf(l->o.log, "ives-%s: cannot list the writers matched on the status or run statistics: counted as a "
                "foreign one\n", lab_service_name(l->self));
        unsorted = 1;
    }
    uint64_t n = unsorted + l->status_pins.foreign_writers + l->stats_pins.foreign_writers;
    for (int t = 0; t < IVES_NTOPICS; t++) {
        if (l->in[t].reader <= 0)
            continue;
        (void)lab_pin_classify_locked(l, l->in[t].reader, &l->in[t].pins,
                                      (int)ives_topic_publisher((enum ives_topic)t),
                                      lab_input_topic_name(l->o.external, l->self, (enum ives_topic)t), hs);
        n += l->in[t].pins.foreign_writers + lab_pin_watch_foreign_locked(l, (enum ives_topic)t);
    }
    n += l->watch.overflow;
    pthread_mutex_unlock(&l->pin_lock);
    return n;
}

uint64_t lab_pin_foreign(struct ives_lab *l, const struct lab_pin_cache *c)
{
    pthread_mutex_lock(&l->pin_lock);
    uint64_t n = c->foreign;
    pthread_mutex_unlock(&l->pin_lock);
    return n;
}
