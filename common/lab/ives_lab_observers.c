/*
 * ives_lab_observers: the readers outside the lab that the start handshake
 * waits for, so that they miss no sample (--observers N; docs/protocol.md,
 * "Observers"). An observer is a participant that is none of the lab's and
 * has a reader, in the lab's partition, on one of the five data topics, as
 * discovery announces it (DCPSSubscription); observers are counted by
 * participant. The handshake ends only when N of them are there and every
 * writer of this process has matched each of their readers on its topic:
 * the data are volatile, so a reader matched after the first sample would
 * miss it. The recorder names them with its counts.
 */
#include <string.h>

#include "dds/dds.h"
#include "ives_lab_node.h"
#include "ives_lab_topics.h"

/* The readers of observers on the data topics, from discovery. */
#define LAB_OBSERVER_READERS 64
struct lab_observer_reader {
    dds_guid_t reader, participant;
    int topic;
};

static bool lab_observers_same(const dds_guid_t *a, const dds_guid_t *b)
{
    return memcmp(a->v, b->v, sizeof a->v) == 0;
}

/* Every reader of an observer announced so far; how many (at most max). */
static dds_return_t lab_observers_readers(struct ives_lab *l, struct lab_observer_reader *r, int max)
{
    void *ptrs[LAB_OBSERVER_READERS] = {NULL};
    dds_sample_info_t info[LAB_OBSERVER_READERS];
    /* read, not take: the list is rebuilt from what discovery holds */
    dds_return_t n = dds_read(l->observer_reader, ptrs, info, LAB_OBSERVER_READERS, LAB_OBSERVER_READERS);
    if (n < 0)
        return n;
    int k = 0;
    pthread_mutex_lock(&l->pin_lock);
    for (dds_return_t i = 0; i < n && k < max; i++) {
        const dds_builtintopic_endpoint_t *ep = ptrs[i];
        if (!info[i].valid_data || info[i].instance_state != DDS_IST_ALIVE || !ep->topic_name ||
            lab_pin_of_lab(l, &ep->participant_key) || !lab_pin_in_partition(l, ep->qos))
            continue;
        for (int t = 0; t < IVES_NTOPICS; t++)
            if (strcmp(ep->topic_name, ives_topic_table[t].name) == 0)
                r[k++] = (struct lab_observer_reader){.reader = ep->key, .participant = ep->participant_key, .topic = t};
    }
    pthread_mutex_unlock(&l->pin_lock);
    if (n > 0)
        dds_return_loan(l->observer_reader, ptrs, n);
    return k;
}

/* Whether writer w has matched the reader of GUID g. */
static bool lab_observers_matched(dds_entity_t w, const dds_guid_t *g)
{
    dds_instance_handle_t hs[LAB_OBSERVER_READERS];
    dds_return_t n = dds_get_matched_subscriptions(w, hs, LAB_OBSERVER_READERS);
    for (dds_return_t i = 0; i < n && i < LAB_OBSERVER_READERS; i++) {
        dds_builtintopic_endpoint_t *ep = dds_get_matched_subscription_data(w, hs[i]);
        bool same = ep && lab_observers_same(&ep->key, g);
        dds_builtintopic_free_endpoint(ep);
        if (same)
            return true;
    }
    return false;
}

int lab_observers_ready(struct ives_lab *l, bool *ready, char *missing, size_t size, size_t *len,
                        struct ives_err *err)
{
    *ready = true;
    if (l->o.observers == 0)
        return 0;
    if (l->observer_reader == 0) {
        l->observer_reader = dds_create_reader(l->participant, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, NULL, NULL);
        DDS_CHECK(l->observer_reader, "dds_create_reader DCPSSubscription");
    }
    struct lab_observer_reader r[LAB_OBSERVER_READERS];
    dds_return_t n = lab_observers_readers(l, r, LAB_OBSERVER_READERS);
    DDS_CHECK(n, "reading DCPSSubscription");
    /* the observers, by participant */
    struct lab_observer o[LAB_OBSERVERS_MAX];
    int n_o = 0;
    for (int i = 0; i < n; i++) {
        int j = 0;
        while (j < n_o && !lab_observers_same(&o[j].participant, &r[i].participant))
            j++;
        if (j == n_o && n_o < LAB_OBSERVERS_MAX)
            o[n_o++] = (struct lab_observer){.participant = r[i].participant, .topics = 0};
        if (j < n_o)
            o[j].topics |= BIT(r[i].topic);
    }
    if (n_o < l->o.observers) {
        *ready = false;
        *len += (size_t)snprintf(missing + *len, size - *len, "%sobservers %d of %d (--observers)", *len ? ", " : "",
                                 n_o, l->o.observers);
        return 0;
    }
    for (int i = 0; i < n; i++) {
        dds_entity_t w = l->out[r[i].topic].writer;
        if (w > 0 && !lab_observers_matched(w, &r[i].reader)) {
            *ready = false;
            *len += (size_t)snprintf(missing + *len, size - *len, "%san observer's %s reader", *len ? ", " : "",
                                     ives_topic_table[r[i].topic].name);
            return 0;
        }
    }
    for (int j = 0; j < n_o; j++)
        lab_pin_participant_info(l, &o[j].participant, o[j].host, sizeof o[j].host, &o[j].pid);
    memcpy(l->observers, o, sizeof o[0] * (size_t)n_o);
    l->n_observers = n_o;
    return 0;
}

int ives_lab_observers_text(const struct ives_lab *l, char *buf, size_t size)
{
    size_t len = 0;
    buf[0] = '\0';
    for (int j = 0; j < l->n_observers && len < size; j++) {
        char gs[LAB_GUID_STR];
        lab_pin_guid_str(&l->observers[j].participant, gs);
        len += (size_t)snprintf(buf + len, size - len, "%sparticipant %s on host %s (pid %d):", j ? "; " : "", gs,
                                l->observers[j].host, l->observers[j].pid);
        for (int t = 0; t < IVES_NTOPICS && len < size; t++)
            if (l->observers[j].topics & BIT(t))
                len += (size_t)snprintf(buf + len, size - len, " %s", ives_topic_table[t].name);
    }
    return l->n_observers;
}
