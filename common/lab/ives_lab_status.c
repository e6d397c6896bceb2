/*
 * ives_lab_status: the status topic (docs/architecture.md, "Start
 * handshake"; "How a service ends"): this service's status, its peers'
 * (a failure owed to whom, passed on down a chain), and the start
 * handshake.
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
            /* each output's writer, and its copy's (the recorder's) */
            for (int copy = 0; copy < 2; copy++) {
                dds_entity_t w = copy ? l->out[t].copy_writer : l->out[t].writer;
                if (w <= 0)
                    continue;
                dds_publication_matched_status_t pm;
                DDS_CHECK(dds_get_publication_matched_status(w, &pm), "matched status");
                int want = copy ? lab_copy_readers_of(l->o.external, (enum ives_topic)t) : lab_readers_of(l->o.external, (enum ives_topic)t);
                if ((int)pm.current_count < want)
                    len += (size_t)snprintf(missing + len, sizeof missing - len, "%s%s readers %d of %d",
                                            len ? ", " : "", copy ? ives_topic_table[t].copy_name
                                                                  : ives_topic_table[t].name,
                                            (int)pm.current_count, want);
                if (len >= sizeof missing)
                    len = sizeof missing - 1;
            }
            if (l->in[t].reader > 0) {
                dds_subscription_matched_status_t sm;
                DDS_CHECK(dds_get_subscription_matched_status(l->in[t].reader, &sm), "matched status");
                if (sm.current_count < 1)
                    len += (size_t)snprintf(missing + len, sizeof missing - len, "%s%s writer (the %s)",
                                            len ? ", " : "", lab_input_topic_name(l->o.external, l->self, (enum ives_topic)t),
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
            for (int copy = 0; copy < 2; copy++) {
                dds_entity_t w = copy ? l->out[t].copy_writer : l->out[t].writer;
                const char *name = copy ? ives_topic_table[t].copy_name : ives_topic_table[t].name;
                if (w <= 0)
                    continue;
                int ours = lab_pin_lab_readers(l, w);
                if (ours < 0)
                    return ives_err_set(err, "the readers matched on %s: %s", name, dds_strretcode(ours));
                int want = copy ? lab_copy_readers_of(l->o.external, (enum ives_topic)t) : lab_readers_of(l->o.external, (enum ives_topic)t);
                if (ours < want) {
                    all_ready = false;
                    len += (size_t)snprintf(missing + len, sizeof missing - len,
                                            "%s%s readers of the peers %d of %d", len ? ", " : "", name, ours, want);
                    if (len >= sizeof missing)
                        len = sizeof missing - 1;
                }
            }
        }
        /* last: the observers (--observers), whose readers every writer must have */
        if (all_ready && lab_observers_ready(l, &all_ready, missing, sizeof missing, &len, err) < 0)
            return -1;
        if (len >= sizeof missing)
            len = sizeof missing - 1;
        if (all_ready)
            return lab_pin_handshake_done(l, err);
        if (ives_clock_s() > deadline) {
            /* the peers never heard from at all: not started, or elsewhere */
            char silent[128] = "";
            for (int s = 0; s < IVES_NSERVICES; s++)
                if (s != (int)l->self && l->peer_state[s] < 0)
                    snprintf(silent + strlen(silent), sizeof silent - strlen(silent), "%s%s", silent[0] ? ", " : "",
                             lab_service_name((enum ives_service)s));
            return ives_err_set(err, "start: after %g s still waiting for %s%s%s (is every service "
                                "running, with the same --run-id and domain?)", l->o.timeout_s, missing,
                                silent[0] ? "; no status at all from the " : "", silent);
        }
        dds_return_t rc = dds_waitset_wait(l->status_waitset, NULL, 0, LAB_TICK_NS);
        if (rc < 0)
            return ives_err_set(err, "dds_waitset_wait: %s", dds_strretcode(rc));
    }
}
