/*
 * recorder_rt: ives-recorder in real time. For each run it announces that it
 * is ready (the start barrier), then takes every sample and every service's
 * statistics as they arrive: samples go to the topic CSVs and the results,
 * with the recorder's own measure of their latency; the statistics build the
 * run's real-time account (per topic, per service, and tau_real), and the
 * plant states the run's outages (ives_run_result_actuation). A run is
 * closed once every service's statistics are in (but those of a lost
 * controller, which the lab survives) and the topics have been
 * quiet for a moment; a sample of the next run that comes before that
 * (the samples stamped 0 of its start) waits for its run.
 */
#include <stdlib.h>
#include <string.h>

#include "ives_clock.h"
#include "ives_hist.h"
#include "ives_seq.h"
#include "recorder.h"

/* After the last statistics of a run, how long the topics must be quiet. */
#define RECORDER_QUIET_NS 100000000LL
/* Samples of the next run held while a run closes (its stamp-0 samples). */
#define RECORDER_DEFER_MAX 16

struct recorder_deferred {
    enum ives_topic topic;
    uint32_t run;
    uint64_t seq;
    struct ives_lab_meta meta;
    void *mem;
};

struct recorder_rt {
    struct recorder_deferred deferred[RECORDER_DEFER_MAX];
    int n_deferred;
    struct ives_seq seq[IVES_NTOPICS];   /* from the first number seen */
    bool stats_from[IVES_NSERVICES];
};

static void recorder_rt_account_init(struct ives_service_ctx *c, struct ives_rt_result *rt, uint32_t run)
{
    const struct ives_run_spec *spec = &c->specs[run];
    rt->duration_s = c->s.run.duration_s;
    rt->injected_control_ms = c->s.latency.delay_ms[IVES_LINK_CONTROL] +
                              (spec->structure == PLANT_ASS_DVAS ? spec->tau_ms : 0.0);
    ives_hist_reset(&rt->tau);
    ives_hist_reset(&rt->tau_sched);
    rt->n_clocks = 0;
    rt->clocks_uncertain = false;
    for (int t = 0; t < IVES_NTOPICS; t++) {
        struct ives_rt_link *l = &rt->link[t];
        snprintf(l->name, sizeof l->name, "%s", ives_topic_name((enum ives_topic)t));
        snprintf(l->publisher, sizeof l->publisher, "%s", ives_service_name(ives_topic_publisher((enum ives_topic)t)));
        ives_hist_reset(&l->release);
        ives_hist_reset(&l->arrival);
    }
}

/* A process's clock into the run's account (docs/deploying.md, "Clocks"). */
static void recorder_rt_clock(struct ives_rt_result *rt, const char *name, const struct ives_lab_clock *k,
                              double bound_ms)
{
    if (rt->n_clocks >= (int)(sizeof rt->clock / sizeof rt->clock[0]) || !k->known)
        return;
    struct ives_rt_clock *o = &rt->clock[rt->n_clocks++];
    snprintf(o->name, sizeof o->name, "%s", name);
    o->reference = k->reference;
    o->offset_ms = k->offset_ns * 1e-6;
    o->uncertainty_ms = k->uncertainty_ns * 1e-6;
    o->probes = k->probes;
    o->drift_ms = k->drift_ns * 1e-6;
    if (!o->reference && (o->uncertainty_ms > bound_ms || o->drift_ms > bound_ms))
        rt->clocks_uncertain = true;
}

/* A service's statistics into the run's account. */
static void recorder_rt_merge(struct ives_rt_result *rt, const struct ives_lab_run_stats *st, double clock_bound_ms)
{
    recorder_rt_clock(rt, ives_service_name(st->service), &st->clock, clock_bound_ms);
    if (rt->n_services < IVES_RT_MAX_SERVICES) {
        struct ives_rt_service *v = &rt->service[rt->n_services++];
        snprintf(v->name, sizeof v->name, "%s", ives_service_name(st->service));
        v->slots = st->slots;
        v->misses = st->misses;
        v->skipped = st->skipped;
        v->overrun_max_ns = st->overrun_max_ns;
        v->overrun_total_ns = st->overrun_total_ns;
        v->wake = *st->wake;
        snprintf(v->sched, sizeof v->sched, "%s", st->sched);
    }
    for (int t = 0; t < IVES_NTOPICS; t++) {
        struct ives_rt_link *l = &rt->link[t];
        if (ives_topic_publisher((enum ives_topic)t) == st->service) {
            l->published = st->published;
            l->deadline_misses = st->misses;
        }
        const struct ives_lab_input_stats *in = &st->in[t];
        if (!in->present)
            continue;
        l->consumers++;
        l->received += in->received;
        l->lost += in->lost;
        l->injected_lost += in->injected_lost;
        l->stale += in->stale;
        l->reordered += in->reordered;
        if (rt->n_uses < IVES_RT_MAX_USES) {
            struct ives_rt_use *u = &rt->use[rt->n_uses++];
            snprintf(u->topic, sizeof u->topic, "%s", l->name);
            snprintf(u->publisher, sizeof u->publisher, "%s", l->publisher);
            snprintf(u->consumer, sizeof u->consumer, "%s", ives_service_name(st->service));
            u->physics = ives_link_is_physics((enum ives_topic)t, st->service);
            u->stale = in->stale;
            u->outages = in->outages;
            u->outage_start_s = in->outages ? in->outage_start_ns * 1e-9 : -1.0;
            u->outage_s = in->outage_ns * 1e-9;
            u->outage_total_s = in->outage_total_ns * 1e-9;
        }
        ives_hist_merge(&l->release, in->release);
        ives_hist_merge(&l->arrival, in->arrival);
    }
    if (st->service == IVES_S_PLANT)
        ives_hist_merge(&rt->tau, st->tau);
    if (st->service == IVES_S_CONTROLLER)
        ives_hist_merge(&rt->tau_sched, st->tau_sched);
}

/* A sample of the run being recorded. */
static int recorder_rt_sample(struct recorder *r, struct recorder_rt *q, struct ives_rt_result *rt, enum ives_topic t,
                              uint32_t run, uint64_t seq, const void *sample, const struct ives_lab_meta *meta,
                              struct ives_err *err)
{
    struct ives_rt_link *l = &rt->link[t];
    uint64_t gap;
    ives_seq_take(&q->seq[t], seq, &gap);
    l->recorder_lost += gap;
    return recorder_take(r, t, run, sample, meta, err);
}

static int recorder_rt_defer(struct recorder_rt *q, const struct ives_lab_event *ev, struct ives_err *err)
{
    if (q->n_deferred >= RECORDER_DEFER_MAX)
        return ives_err_set(err, "%s of run %u arrived while run %u was still open, with %d others",
                            ives_topic_name(ev->topic), (unsigned)ev->run_index, (unsigned)ev->run_index - 1,
                            RECORDER_DEFER_MAX);
    struct recorder_deferred *d = &q->deferred[q->n_deferred];
    d->mem = malloc(ives_topic_mem_size(ev->topic));
    if (!d->mem)
        return ives_err_set(err, "out of memory");
    memcpy(d->mem, ev->sample, ives_topic_mem_size(ev->topic));
    d->topic = ev->topic;
    d->run = ev->run_index;
    d->seq = ev->seq;
    d->meta = ev->meta;
    q->n_deferred++;
    return 0;
}

/* Takes, for run `run`, the samples held while the last run closed. */
static int recorder_rt_undefer(struct recorder *r, struct recorder_rt *q, struct ives_rt_result *rt, uint32_t run,
                               struct ives_err *err)
{
    int rc = 0, kept = 0;
    for (int i = 0; i < q->n_deferred; i++) {
        struct recorder_deferred *d = &q->deferred[i];
        if (d->run == run && rc == 0)
            rc = recorder_rt_sample(r, q, rt, d->topic, run, d->seq, d->mem, &d->meta, err);
        if (d->run > run) {
            q->deferred[kept++] = *d;
            continue;
        }
        free(d->mem);
    }
    q->n_deferred = kept;
    return rc;
}

/* Whether every service's statistics of the run are in, but for a service
 * that was lost (the controller, whose loss the lab survives in real time). */
static bool recorder_rt_accounts_in(struct ives_service_ctx *c, const struct recorder_rt *q)
{
    for (int s = 0; s < IVES_NSERVICES; s++)
        if (s != IVES_S_RECORDER && !q->stats_from[s] && !ives_lab_rt_lost(c->lab, (enum ives_service)s))
            return false;
    return true;
}

static int recorder_rt_one_run(struct ives_service_ctx *c, struct recorder *r, struct recorder_rt *q, uint32_t run,
                               struct ives_err *err)
{
    if (recorder_begin_run(c, r, run, err) < 0)
        return -1;
    struct ives_run_result *res = &r->results[run];
    if (ives_run_result_rt(res) < 0)
        return ives_err_set(err, "out of memory");
    struct ives_rt_result *rt = res->rt;
    recorder_rt_account_init(c, rt, run);
    memset(q->stats_from, 0, sizeof q->stats_from);
    int rc = recorder_rt_undefer(r, q, rt, run, err);
    int64_t t0;
    if (rc == 0)
        rc = ives_lab_rt_arm(c->lab, run, &t0, err);
    if (rc != 0)
        return rc;
    const int64_t timeout_ns = (int64_t)(c->opts.timeout_s * 1e9);
    int64_t last_event = ives_mono_ns();
    for (;;) {
        struct ives_lab_event ev;
        int64_t now = ives_mono_ns();
        rc = ives_lab_rt_next(c->lab, now + RECORDER_QUIET_NS, &ev, err);
        if (rc != 0)
            return rc;
        now = ives_mono_ns();
        if (ev.kind == IVES_LAB_EV_SAMPLE) {
            if (ev.run_index == run)
                rc = recorder_rt_sample(r, q, rt, ev.topic, run, ev.seq, ev.sample, &ev.meta, err);
            else if (ev.run_index > run)
                rc = recorder_rt_defer(q, &ev, err);
            if (rc != 0)
                return rc;
            last_event = now;
        } else if (ev.kind == IVES_LAB_EV_STATS) {
            if (ev.run_index == run && !q->stats_from[ev.stats->service]) {
                q->stats_from[ev.stats->service] = true;
                recorder_rt_merge(rt, ev.stats, c->s.realtime.max_clock_uncertainty_ms);
            }
            last_event = now;
        } else if (recorder_rt_accounts_in(c, q)) {
            break; /* every account is in, and the topics went quiet */
        }
        /* a run lasts duration_s; past that, a silent lab is a fault */
        if (now - last_event > timeout_ns && now > t0 + (int64_t)(c->s.run.duration_s * 1e9)) {
            char missing[128] = "";
            int first = -1;
            for (int s = 0; s < IVES_NSERVICES; s++)
                if (s != IVES_S_RECORDER && !q->stats_from[s]) {
                    snprintf(missing + strlen(missing), sizeof missing - strlen(missing), "%s%s",
                             missing[0] ? ", " : "", ives_service_name((enum ives_service)s));
                    if (first < 0)
                        first = s;
                }
            ives_err_set(err, "timeout: run %u ended, but no statistics from the %s within %g s", (unsigned)run,
                         missing, c->opts.timeout_s);
            /* owed to the first silent one (exit 10 + s) */
            if (first >= 0)
                err->culprit = 1 + first;
            return IVES_RC_ERROR;
        }
    }
    if (rt->link[IVES_T_PLANT_STATE].recorder_lost)
        r->incomplete = true;
    rt->controller_lost = !q->stats_from[IVES_S_CONTROLLER];
    struct ives_lab_clock own;
    ives_lab_rt_clock(c->lab, &own);
    recorder_rt_clock(rt, ives_service_name(IVES_S_RECORDER), &own, c->s.realtime.max_clock_uncertainty_ms);
    return ives_run_result_end(res, err);
}

int recorder_run_realtime(struct ives_service_ctx *c, struct recorder *r, struct ives_err *err)
{
    struct recorder_rt *q = calloc(1, sizeof *q);
    if (!q)
        return ives_err_set(err, "out of memory");
    for (int t = 0; t < IVES_NTOPICS; t++)
        q->seq[t].from_first = true;
    int rc = 0;
    for (uint32_t run = 0; rc == 0 && run < (uint32_t)c->n_runs; run++)
        rc = recorder_rt_one_run(c, r, q, run, err);
    for (int i = 0; i < q->n_deferred; i++)
        free(q->deferred[i].mem);
    free(q);
    return rc;
}
