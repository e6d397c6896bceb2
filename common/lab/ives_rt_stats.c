/*
 * ives_rt_stats: the lab in real time, its accounts: each service's run statistics
 * (pacing and, per input, counts, outages and latency histograms) to the
 * recorder, and the recorder's pump of samples and statistics in arrival
 * order
 * (docs/architecture.md, "Real time"; the whole in ives_rt.c's opening
 * comment). Units: ns on CLOCK_MONOTONIC, ms in the scenario.
 */
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <time.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include "dds/dds.h"
#include "ives.h"
#include "ives_array.h"
#include "ives_clock.h"
#include "ives_hist.h"
#include "ives_latency.h"
#include "ives_lab_node.h"
#include "ives_rt_node.h"
#include "ives_lab_topics.h"
#include "ives_pace.h"
#include "ives_rng.h"
#include "ives_scenario.h"
#include "ives_seq.h"

/* Statistics ---------------------------------------------------------------- */

/* A histogram as its nonzero bins, into buf (IVES_HIST_BINS entries). */
static void rt_hist_to_idl(const struct ives_hist *h, ives_Hist *o, ives_HistBin *buf)
{
    uint32_t n = 0;
    for (int b = 0; b < IVES_HIST_BINS; b++)
        if (h->bin[b])
            buf[n++] = (ives_HistBin){.bin = (uint32_t)b, .count = h->bin[b]};
    *o = (ives_Hist){.count = h->count, .min_ns = h->min_ns, .max_ns = h->max_ns, .sum_ns = h->sum_ns,
                     .bins = {._maximum = n, ._length = n, ._buffer = buf, ._release = false}};
}

static int rt_hist_from_idl(const ives_Hist *o, struct ives_hist *h, const char *what, struct ives_err *err)
{
    ives_hist_reset(h);
    uint64_t total = 0;
    for (uint32_t i = 0; i < o->bins._length; i++) {
        const ives_HistBin *b = &o->bins._buffer[i];
        if (b->bin >= IVES_HIST_BINS)
            return ives_err_set(err, "%s: histogram bin %u is beyond the %d bins", what, (unsigned)b->bin,
                                IVES_HIST_BINS);
        ives_hist_add_bin(h, (int)b->bin, b->count);
        total += b->count;
    }
    if (total != o->count || !isfinite(o->sum_ns) || (o->count && o->min_ns > o->max_ns))
        return ives_err_set(err, "%s: the histogram is inconsistent (%llu in its bins, count %llu)", what,
                            (unsigned long long)total, (unsigned long long)o->count);
    ives_hist_set_extremes(h, o->min_ns, o->max_ns, o->sum_ns);
    return 0;
}

ives_return_t ives_lab_rt_run_end(struct ives_lab *l, uint32_t run, const struct ives_pace *pace,
                        const struct ives_hist *tau, const struct ives_hist *tau_sched, struct ives_err *err)
{
    struct lab_rt *rt = l->rt;
    if (l->stats_writer <= 0)
        return 0;
    const int n_hist = 3 + 2 * IVES_NTOPICS;
    ives_HistBin *bins = malloc(sizeof *bins * (size_t)IVES_HIST_BINS * (size_t)n_hist);
    ives_InputStats inputs[IVES_NTOPICS];
    struct ives_hist *snap = malloc(sizeof *snap * 2 * IVES_NTOPICS);
    if (!bins || !snap) {
        free(bins);
        free(snap);
        return ives_err_set(err, "out of memory");
    }
    ives_RunStats st;
    memset(&st, 0, sizeof st);
    snprintf(st.run_id, sizeof st.run_id, "%s", l->o.run_id);
    snprintf(st.service, sizeof st.service, "%s", lab_service_name(l->self));
    st.run_index = run;
    st.t_ns = l->t_ns;
    st.seq = l->stats_seq++;
    st.scenario_hash = l->hash;
    st.wall_ns = ives_mono_ns();
    struct ives_lab_clock ck;
    ives_lab_rt_clock(l, &ck);
    st.clock_offset_ns = ck.offset_ns;
    st.clock_uncertainty_ns = ck.uncertainty_ns;
    st.clock_probes = ck.probes;
    st.clock_drift_ns = ck.drift_ns;
    st.slots = pace->slots;
    st.deadline_misses = pace->misses;
    st.skipped = pace->skipped;
    st.overrun_max_ns = pace->overrun_max_ns;
    st.overrun_total_ns = pace->overrun_total_ns;
    rt_hist_to_idl(&pace->wake, &st.wake, bins);
    struct ives_hist none;
    ives_hist_reset(&none);
    rt_hist_to_idl(tau ? tau : &none, &st.tau_real, bins + IVES_HIST_BINS);
    rt_hist_to_idl(tau_sched ? tau_sched : &none, &st.tau_sched, bins + 2 * IVES_HIST_BINS);
    for (int t = 0; t < IVES_NTOPICS; t++)
        if (l->out[t].writer > 0)
            st.published += l->out[t].seq - rt->published_at_begin[t];
    snprintf(st.sched, sizeof st.sched, "%s", rt->sched);
    uint32_t n_in = 0;
    pthread_mutex_lock(&rt->lock);
    for (int t = 0; t < IVES_NTOPICS; t++) {
        struct rt_input *in = &rt->in[t];
        if (!in->active)
            continue;
        rt_physics_close(in);
        snap[2 * n_in] = in->arrival;
        snap[2 * n_in + 1] = in->release;
        inputs[n_in] = (ives_InputStats){.topic = (uint32_t)t, .received = in->received, .lost = in->lost,
                                         .injected_lost = in->injected_lost, .stale = in->stale,
                                         .reordered = in->reordered, .outages = in->outages,
                                         .outage_start_ns = in->outage_start_ns, .outage_ns = in->outage_ns,
                                         .outage_total_ns = in->outage_total_ns};
        n_in++;
    }
    pthread_mutex_unlock(&rt->lock);
    for (uint32_t i = 0; i < n_in; i++) {
        rt_hist_to_idl(&snap[2 * i], &inputs[i].arrival, bins + (size_t)(3 + 2 * i) * IVES_HIST_BINS);
        rt_hist_to_idl(&snap[2 * i + 1], &inputs[i].release, bins + (size_t)(4 + 2 * i) * IVES_HIST_BINS);
    }
    st.inputs = (dds_sequence_ives_InputStats){._maximum = n_in, ._length = n_in, ._buffer = inputs,
                                               ._release = false};
    dds_return_t rc = dds_write(l->stats_writer, &st);
    free(snap);
    free(bins);
    if (rc < 0)
        return ives_err_set(err, "writing the statistics of run %u: %s", (unsigned)run, dds_strretcode(rc));
    return 0;
}

/* The recorder's pump -------------------------------------------------------- */

static enum ives_service rt_service_of(const char *name)
{
    for (int s = 0; s < IVES_NSERVICES; s++)
        if (strcmp(name, lab_service_name((enum ives_service)s)) == 0)
            return (enum ives_service)s;
    return IVES_NSERVICES;
}

/* Decodes a RunStats sample into rt->stats. */
static int rt_decode_stats(struct lab_rt *rt, const ives_RunStats *st, struct ives_err *err)
{
    struct ives_lab_run_stats *o = &rt->stats;
    memset(o, 0, sizeof *o);
    o->service = rt_service_of(st->service);
    if (o->service == IVES_NSERVICES || o->service == IVES_S_RECORDER)
        return ives_err_set(err, "run statistics from an unknown service '%.15s'", st->service);
    o->run_index = st->run_index;
    o->slots = st->slots;
    o->misses = st->deadline_misses;
    o->skipped = st->skipped;
    o->published = st->published;
    o->overrun_max_ns = st->overrun_max_ns;
    o->overrun_total_ns = st->overrun_total_ns;
    snprintf(o->sched, sizeof o->sched, "%s", st->sched);
    if (st->clock_uncertainty_ns < 0 || st->clock_drift_ns < 0)
        return ives_err_set(err, "run statistics of the %s: clock uncertainty %lld ns, drift %lld ns: not an "
                            "account of a clock", lab_service_name(o->service),
                            (long long)st->clock_uncertainty_ns, (long long)st->clock_drift_ns);
    o->clock = (struct ives_lab_clock){.known = true, .reference = o->service == IVES_S_PLANT,
                                       .offset_ns = st->clock_offset_ns,
                                       .uncertainty_ns = st->clock_uncertainty_ns,
                                       .probes = st->clock_probes, .drift_ns = st->clock_drift_ns};
    o->wake = &rt->stats_hist[0];
    o->tau = &rt->stats_hist[1];
    o->tau_sched = &rt->stats_hist[2];
    char what[64];
    snprintf(what, sizeof what, "run statistics of the %s", lab_service_name(o->service));
    if (rt_hist_from_idl(&st->wake, o->wake, what, err) < 0 || rt_hist_from_idl(&st->tau_real, o->tau, what, err) < 0 ||
        rt_hist_from_idl(&st->tau_sched, o->tau_sched, what, err) < 0)
        return -1;
    for (uint32_t i = 0; i < st->inputs._length; i++) {
        const ives_InputStats *s = &st->inputs._buffer[i];
        if (s->topic >= IVES_NTOPICS || o->in[s->topic].present)
            return ives_err_set(err, "%s: input %u is not a topic, or is repeated", what, (unsigned)s->topic);
        struct ives_lab_input_stats *d = &o->in[s->topic];
        d->present = true;
        d->received = s->received;
        d->lost = s->lost;
        d->injected_lost = s->injected_lost;
        d->stale = s->stale;
        d->reordered = s->reordered;
        /* an account of outages the sender can have kept */
        if (s->outages == 0 ? s->outage_start_ns != -1 || s->outage_ns != 0 || s->outage_total_ns != 0
                            : s->outage_start_ns < 0 || s->outage_ns < 0 || s->outage_total_ns < s->outage_ns)
            return ives_err_set(err, "%s: input %u: outages %u, outage_start_ns %lld, outage_ns %lld, "
                                "outage_total_ns %lld: not an account of outages", what, (unsigned)s->topic,
                                (unsigned)s->outages, (long long)s->outage_start_ns, (long long)s->outage_ns,
                                (long long)s->outage_total_ns);
        d->outages = s->outages;
        d->outage_start_ns = s->outage_start_ns;
        d->outage_ns = s->outage_ns;
        d->outage_total_ns = s->outage_total_ns;
        d->arrival = &rt->stats_hist[3 + 2 * s->topic];
        d->release = &rt->stats_hist[4 + 2 * s->topic];
        if (rt_hist_from_idl(&s->arrival, d->arrival, what, err) < 0 ||
            rt_hist_from_idl(&s->release, d->release, what, err) < 0)
            return -1;
    }
    return 0;
}

/* The next sample or statistics waiting, into ev: IVES_RC_OK, IVES_RC_NONE
 * when nothing waits, or IVES_RC_ERROR. The samples come first, in the
 * order they arrived: a service's statistics follow its last sample on the
 * same socket, so they are queued by the time its statistics are read. */
static ives_return_t rt_pump_once(struct ives_lab *l, struct ives_lab_event *ev, struct ives_err *err)
{
    struct lab_rt *rt = l->rt;
    pthread_mutex_lock(&rt->lock);
    if (rt->rq_head < rt->rq_n) {
        struct rt_record r = rt->rq[rt->rq_head++];
        if (rt->rq_head == rt->rq_n)
            rt->rq_head = rt->rq_n = 0;
        memcpy(rt->mem[r.topic], r.mem, ives_topic_table[r.topic].mem_size);
        lab_pool_put(&rt->in[r.topic].pool, r.mem);
        pthread_mutex_unlock(&rt->lock);
        memset(ev, 0, sizeof *ev);
        ev->kind = IVES_LAB_EV_SAMPLE;
        ev->topic = r.topic;
        ev->run_index = r.h.run_index;
        ev->t_ns = r.h.t_ns;
        ev->seq = r.h.seq;
        ev->meta = r.h.meta;
        ev->sample = rt->mem[r.topic];
        lab_count_seq(&l->in[r.topic], ev->seq);
        return IVES_RC_OK;
    }
    pthread_mutex_unlock(&rt->lock);
    if (l->stats_reader > 0) {
        void *loan = NULL;
        struct lab_header h;
        ives_return_t rc = lab_take(l, l->stats_reader, IVES_NTOPICS, &loan, &h, err);
        if (rc != IVES_RC_OK)
            return rc;
        if (rt_decode_stats(rt, loan, err) < 0) {
            rc = IVES_RC_ERROR;
        } else {
            memset(ev, 0, sizeof *ev);
            ev->kind = IVES_LAB_EV_STATS;
            ev->run_index = h.run_index;
            ev->stats = &rt->stats;
        }
        dds_return_loan(l->stats_reader, &loan, 1);
        return rc;
    }
    return IVES_RC_NONE;
}

ives_return_t ives_lab_rt_next(struct ives_lab *l, int64_t until_ns, struct ives_lab_event *ev, struct ives_err *err)
{
    struct lab_rt *rt = l->rt;
    if (!rt->waitset) {
        rt->waitset = dds_create_waitset(l->participant);
        DDS_CHECK(rt->waitset, "dds_create_waitset");
        /* not the samples: the listeners queue them, and the queue is
         * emptied at each wake-up, at the latest every RT_CHECK_NS */
        dds_entity_t kc = dds_create_readcondition(l->stats_reader, DDS_ANY_STATE);
        DDS_CHECK(kc, "dds_create_readcondition ives_run_stats");
        DDS_CHECK(dds_waitset_attach(rt->waitset, kc, IVES_NTOPICS), "dds_waitset_attach");
        /* not the status: it stays readable until the throttled poll takes
         * it, and would wake the wait at once; the wait ends every
         * RT_CHECK_NS to look at it */
        DDS_CHECK(dds_waitset_attach(rt->waitset, l->guard, IVES_NTOPICS + 1), "dds_waitset_attach");
    }
    for (;;) {
        if (lab_signalled())
            return IVES_RC_STOPPED;
        ives_return_t got = rt_pump_once(l, ev, err);
        if (got == IVES_RC_ERROR)
            return IVES_RC_ERROR;
        if (got == IVES_RC_OK)
            return IVES_RC_OK;
        int rc = ives_lab_rt_check(l, err);
        if (rc != 0)
            return rc;
        int64_t now = ives_mono_ns();
        if (now >= until_ns) {
            memset(ev, 0, sizeof *ev);
            ev->kind = IVES_LAB_EV_NONE;
            return 0;
        }
        int64_t wait = until_ns < now + RT_CHECK_NS ? until_ns - now : RT_CHECK_NS;
        dds_return_t w = dds_waitset_wait(l->rt->waitset, NULL, 0, wait);
        if (w < 0)
            return ives_err_set(err, "dds_waitset_wait: %s", dds_strretcode(w));
    }
}
