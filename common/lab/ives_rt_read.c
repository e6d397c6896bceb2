/*
 * ives_rt_read: the lab in real time, reading: a service takes the newest sample
 * handed over when its period comes and never waits for one (the samples
 * stamped 0 excepted); its age against its link's bound is counted, and on
 * a physics link a long stale stretch is a physics outage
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

/* The newest sample handed over becomes the reader's own copy, with all
 * that judges it (its stamp, and the delay injected on it for the staleness
 * bound). Under lab_rt.lock. */
static void rt_copy_newest(struct rt_input *in, const struct ives_topic_info *ti)
{
    memcpy(in->copy, in->newest.mem, ti->mem_size);
    in->copy_seq = in->newest.seq;
    in->copy_valid = true;
    in->copy_meta = in->newest.meta;
    in->copy_t_ns = in->newest.t_ns;
    in->copy_inject_ns = in->newest.inject_ns;
}

/* No first sample of t from its publisher within --timeout: blamed on it. */
static int rt_first_timeout(const struct ives_lab *l, enum ives_topic t, uint32_t run, struct ives_err *err)
{
    const struct ives_topic_info *ti = &ives_topic_table[t];
    ives_err_set(err, "timeout: no %s stamped 0 for run %u from the %s within %g s", ti->name, (unsigned)run,
                 lab_service_name(ti->publisher), l->o.timeout_s);
    return lab_blame(err, ti->publisher);
}

ives_return_t ives_lab_rt_first(struct ives_lab *l, enum ives_topic t, uint32_t run, const void **sample,
                      struct ives_lab_meta *meta, struct ives_err *err)
{
    struct lab_rt *rt = l->rt;
    struct rt_input *in = &rt->in[t];
    const struct ives_topic_info *ti = &ives_topic_table[t];
    if (!in->active)
        return ives_err_set(err, "the %s does not read %s", lab_service_name(l->self), ti->name);
    const double deadline = ives_clock_s() + l->o.timeout_s;
    double dead_since = -1.0;
    for (;;) {
        pthread_mutex_lock(&rt->lock);
        bool got = in->have && in->newest.run_index == run && in->newest.t_ns == 0;
        if (got) {
            rt_copy_newest(in, ti);
            if (meta)
                *meta = in->newest.meta;
        } else if (!rt->failed) {
            struct timespec ts;
            clock_gettime(CLOCK_REALTIME, &ts);
            ts.tv_nsec += 50000000;
            if (ts.tv_nsec >= 1000000000) {
                ts.tv_sec++;
                ts.tv_nsec -= 1000000000;
            }
            pthread_cond_timedwait(&rt->handed, &rt->lock, &ts);
        }
        pthread_mutex_unlock(&rt->lock);
        if (got) {
            *sample = in->copy;
            return 0;
        }
        int rc = ives_lab_rt_check(l, err);
        if (rc != 0)
            return rc;
        /* a producer whose loss is survived: its liveliness is rt_check's */
        if (rt_survivable(t)) {
            if (rt->lost[ti->publisher])
                return IVES_RC_NONE;
            if (ives_clock_s() > deadline)
                return rt_first_timeout(l, t, run, err);
            continue;
        }
        bool matched = false, alive = false;
        if (lab_writer_state(l, t, &matched, &alive, err) < 0)
            return -1;
        double now = ives_clock_s();
        if (!matched || !alive) {
            if (dead_since < 0)
                dead_since = now;
            else if (now - dead_since > LAB_DEAD_NS * 1e-9 && matched && lab_publisher_hidden(l, t))
                return lab_hidden_publisher_err(l, t, err);
            else if (now - dead_since > LAB_DEAD_NS * 1e-9) {
                ives_err_set(err, "lost the %s: its %s writer is %s while the %s waits for the start of run %u",
                             lab_service_name(ti->publisher), ti->name, matched ? "not alive" : "gone",
                             lab_service_name(l->self), (unsigned)run);
                return lab_blame(err, ti->publisher);
            }
        } else {
            dead_since = -1.0;
        }
        if (now > deadline)
            return rt_first_timeout(l, t, run, err);
    }
}

/* What a reader would be handed for run at simulation time t_now_ns:
 * the newest sample, or its own copy (the last of its run) once the next
 * run's samples have come; how old it is, and its staleness bound. A
 * command's age runs from the state it was computed from (its ref_t_ns),
 * any other sample's from its own stamp; the bound is the producer's
 * realtime.stale_periods beyond the delay injected on this very sample, so
 * that a jitter draw or a step in the delay is not staleness. Under the
 * lock; false when none of run has come. */
struct rt_view {
    const struct rt_held *newest;    /* NULL: the reader's copy */
    struct ives_lab_meta meta;
    int64_t t_ns, inject_ns;
    int64_t from_ns;                 /* what its age runs from: the state's stamp, or its own */
    int64_t age_ns, bound_ns;
};
static bool rt_view(const struct rt_input *in, uint32_t run, int64_t t_now_ns, struct rt_view *v)
{
    /* a reader late in its run (the plant catching up at a run's end) may
     * already see the next run's first samples: it keeps the last sample of
     * its own run, held as any other */
    bool next_run = in->have && in->newest.run_index > run && in->copy_valid;
    if (!next_run && (!in->have || in->newest.run_index != run))
        return false;
    bool copy = next_run || (in->copy_valid && in->copy_seq == in->newest.seq);
    v->newest = copy ? NULL : &in->newest;
    v->meta = copy ? in->copy_meta : in->newest.meta;
    v->t_ns = copy ? in->copy_t_ns : in->newest.t_ns;
    v->inject_ns = copy ? in->copy_inject_ns : in->newest.inject_ns;
    v->from_ns = v->meta.ref_t_ns >= 0 ? v->meta.ref_t_ns : v->t_ns;
    v->age_ns = t_now_ns - v->from_ns;
    v->bound_ns = in->period_bound_ns + v->inject_ns;
    return true;
}

ives_return_t ives_lab_rt_peek(struct ives_lab *l, enum ives_topic t, uint32_t run, int64_t t_now_ns,
                     struct ives_lab_meta *meta, int64_t *stamp_ns, bool *stale, struct ives_err *err)
{
    struct lab_rt *rt = l->rt;
    struct rt_input *in = &rt->in[t];
    if (!in->active)
        return ives_err_set(err, "the %s does not read %s", lab_service_name(l->self), ives_topic_table[t].name);
    struct rt_view v;
    pthread_mutex_lock(&rt->lock);
    bool got = rt_view(in, run, t_now_ns, &v);
    pthread_mutex_unlock(&rt->lock);
    if (!got)
        return IVES_RC_NONE;
    if (meta)
        *meta = v.meta;
    if (stamp_ns)
        *stamp_ns = v.t_ns;
    if (stale)
        *stale = v.age_ns > v.bound_ns;
    return 0;
}

/* The end of the current physics outage at t_end_ns: the longest of the
 * run is kept (a short one on a loaded machine must not hide a long one). */
static void rt_physics_end(struct rt_input *in, int64_t t_end_ns)
{
    int64_t len = t_end_ns - in->outage_from_ns;
    if (in->outage_start_ns < 0 || len > in->outage_ns) {
        in->outage_start_ns = in->outage_from_ns;
        in->outage_ns = len;
    }
    in->outage_total_ns += len;
    in->in_outage = false;
}

/* A physics input's use at t_now_ns with the given age: begins or ends a
 * physics outage. The input is stale past its staleness bound (the
 * producer's realtime.stale_periods beyond the injected delay); an outage
 * is a stale stretch longer than realtime.max_stale_periods consecutive
 * periods of its producer, and it is dated from the instant the input went
 * stale. Under the lock; returns 1 when one began, -1 when one ended, 0
 * otherwise. */
static int rt_physics_use(struct rt_input *in, int64_t t_now_ns, int64_t stamp_ns, int64_t age_ns, int64_t inject_ns)
{
    int64_t stale_at = stamp_ns + in->period_bound_ns + inject_ns;
    bool out = age_ns > in->period_bound_ns + in->outage_bound_ns + inject_ns;
    int change = 0;
    if (out && !in->in_outage) {
        in->in_outage = true;
        in->outage_from_ns = stale_at;
        if (in->outage_from_ns > t_now_ns)
            in->outage_from_ns = t_now_ns;
        in->outages++;
        change = 1;
    } else if (!out && in->in_outage) {
        rt_physics_end(in, t_now_ns);
        change = -1;
    }
    in->last_use_ns = t_now_ns;
    return change;
}

/* The end of a run for the physics outages: one still going lasts to the
 * last use. Under the lock. */
void rt_physics_close(struct rt_input *in)
{
    if (in->in_outage)
        rt_physics_end(in, in->last_use_ns);
}

ives_return_t ives_lab_rt_latest(struct ives_lab *l, enum ives_topic t, uint32_t run, int64_t t_now_ns,
                       const void **sample, struct ives_lab_meta *meta, bool *stale, struct ives_err *err)
{
    struct lab_rt *rt = l->rt;
    struct rt_input *in = &rt->in[t];
    const struct ives_topic_info *ti = &ives_topic_table[t];
    if (!in->active)
        return ives_err_set(err, "the %s does not read %s", lab_service_name(l->self), ti->name);
    bool begins = false, old = false;
    int outage = 0;
    struct rt_view v;
    pthread_mutex_lock(&rt->lock);
    if (!rt_view(in, run, t_now_ns, &v)) {
        pthread_mutex_unlock(&rt->lock);
        return IVES_RC_NONE;
    }
    if (v.newest)
        rt_copy_newest(in, ti);
    old = v.age_ns > v.bound_ns;
    if (old) {
        in->stale++;
        begins = !in->stale_episode;
    }
    in->stale_episode = old;
    if (in->physics)
        outage = rt_physics_use(in, t_now_ns, v.from_ns, v.age_ns, v.inject_ns);
    int64_t outage_from = in->outage_from_ns;
    uint32_t outages = in->outages;
    pthread_mutex_unlock(&rt->lock);
    if (outages > RT_OUTAGES_LOGGED)
        outage = 0;
    const char *from = v.meta.ref_t_ns >= 0 ? "computed from the state stamped" : "stamped";
    const int64_t stamp = v.from_ns;
    if (outage > 0)
        fprintf(l->o.log, "ives-%s: PHYSICS OUTAGE on %s (%s -> %s), stale from t = %.6f s: at t = %.6f s the "
                "newest, %s %.6f s, is %.3f ms old, stale for more than realtime.max_stale_periods = %lld periods "
                "of the %s (%.3f ms)%s\n",
                lab_service_name(l->self), ti->name, lab_service_name(ti->publisher), lab_service_name(l->self),
                outage_from * 1e-9, t_now_ns * 1e-9, from, stamp * 1e-9, v.age_ns * 1e-6,
                (long long)rt->s->realtime.max_stale_periods, lab_service_name(ti->publisher),
                in->outage_bound_ns * 1e-6,
                outages == RT_OUTAGES_LOGGED ? "; later ones are counted, not logged" : "");
    else if (outage < 0)
        fprintf(l->o.log, "ives-%s: physics outage on %s ends at t = %.6f s, after %.3f s\n", lab_service_name(l->self),
                ti->name, t_now_ns * 1e-9, (t_now_ns - outage_from) * 1e-9);
    if (begins)
        fprintf(l->o.log, "ives-%s: stale %s at t = %.6f s: the newest, %s %.6f s, is %.3f ms old "
                "(bound %.3f ms)%s\n", lab_service_name(l->self), ti->name, t_now_ns * 1e-9, from,
                stamp * 1e-9, v.age_ns * 1e-6, v.bound_ns * 1e-6,
                t == IVES_T_CONTROL ? "; not applied" : "; holding it");
    *sample = in->copy;
    if (meta)
        *meta = in->copy_meta;
    if (stale)
        *stale = old;
    return 0;
}

uint32_t ives_lab_rt_outages(const struct ives_lab *l)
{
    uint32_t n = 0;
    if (!l->rt)
        return 0;
    /* the reading thread's own counts (an outage is counted as it begins):
     * this is that thread */
    for (int t = 0; t < IVES_NTOPICS; t++)
        n += l->rt->in[t].outages;
    return n;
}

int ives_lab_rt_outage_text(const struct ives_lab *l, char *buf, size_t len)
{
    int n = 0;
    size_t used = 0;
    buf[0] = '\0';
    if (!l->rt)
        return 0;
    for (int t = 0; t < IVES_NTOPICS; t++) {
        const struct rt_input *in = &l->rt->in[t];
        if (!in->outages)
            continue;
        const struct ives_topic_info *ti = &ives_topic_table[t];
        const int64_t from = in->in_outage ? in->outage_from_ns : in->outage_start_ns;
        if (used < len)
            used += (size_t)snprintf(buf + used, len - used, "%s%s (%s -> %s) stale from t = %.3f s%s", n ? ", " : "",
                                     ti->name, lab_service_name(ti->publisher), lab_service_name(l->self),
                                     from * 1e-9, in->in_outage ? ", still" : "");
        n++;
    }
    return n;
}
