/*
 * ives_rt_barrier: the lab in real time, its peers: the writers' liveliness (the
 * controller's loss survived, any other fails the run) and the start
 * barrier of each run (ARMED from every service, then the plant's START)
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

/*
 * The producers' writers of this process's inputs: a producer that was
 * killed sends no status, and its writer's liveliness tells, after the
 * lease and the same grace as in lockstep. One that said DONE has finished
 * every run and may be gone: a reader still behind it (the recorder on a
 * loaded machine) has what it sent. A lost producer whose loss is survived
 * is marked and said once; any other fails. survivable_only: look at those
 * alone (the start barrier, which must not stop on another's).
 */
static int rt_watch_writers(struct ives_lab *l, bool survivable_only, struct ives_err *err)
{
    struct lab_rt *rt = l->rt;
    const int64_t now = ives_mono_ns();
    for (int t = 0; t < IVES_NTOPICS; t++) {
        enum ives_service pub = ives_topic_table[t].publisher;
        if (l->in[t].reader <= 0 || l->peer_state[pub] == ives_SERVICE_DONE || rt->lost[pub] ||
            (survivable_only && !rt_survivable((enum ives_topic)t)))
            continue;
        bool matched = false, alive = false;
        if (lab_writer_state(l, (enum ives_topic)t, &matched, &alive, err) < 0)
            return -1;
        if (matched && alive) {
            rt->dead_since_ns[t] = 0;
            continue;
        }
        if (rt->dead_since_ns[t] == 0) {
            rt->dead_since_ns[t] = now;
            continue;
        }
        if (now - rt->dead_since_ns[t] <= LAB_DEAD_NS)
            continue;
        if (matched && lab_publisher_hidden(l, (enum ives_topic)t)) {
            /* the peer may live: not blamed, and not waited for either (the
             * run is not trusted: ives_lab_foreign_writers) */
            lab_hidden_publisher_err(l, (enum ives_topic)t, err);
            if (!rt_survivable((enum ives_topic)t))
                return -1;
            rt->lost[pub] = true;
            fprintf(l->o.log, "ives-%s: %s; going on without it in real time: the plant runs passive (u = 0)\n",
                    lab_service_name(l->self), err->msg);
            continue;
        }
        if (!rt_survivable((enum ives_topic)t)) {
            ives_err_set(err, "lost the %s: its %s writer has been %s for %g s (lease %g s)", lab_service_name(pub),
                         ives_topic_table[t].name, matched ? "not alive" : "gone", LAB_DEAD_NS * 1e-9,
                         LAB_LEASE_NS * 1e-9);
            return lab_blame(err, pub);
        }
        rt->lost[pub] = true;
        fprintf(l->o.log, "ives-%s: lost the %s: its %s writer has been %s for %g s (lease %g s); going on "
                "without it in real time: the plant runs passive (u = 0), and no later run waits for it\n",
                lab_service_name(l->self), lab_service_name(pub), ives_topic_table[t].name,
                matched ? "not alive" : "gone", LAB_DEAD_NS * 1e-9, LAB_LEASE_NS * 1e-9);
    }
    return 0;
}

bool ives_lab_rt_lost(const struct ives_lab *l, enum ives_service s)
{
    return l->rt && s < IVES_NSERVICES && l->rt->lost[s];
}

ives_return_t ives_lab_rt_check(struct ives_lab *l, struct ives_err *err)
{
    struct lab_rt *rt = l->rt;
    if (lab_signalled())
        return IVES_RC_STOPPED;
    pthread_mutex_lock(&rt->lock);
    bool failed = rt->failed;
    if (failed)
        *err = rt->err;
    pthread_mutex_unlock(&rt->lock);
    if (failed)
        return -1;
    int64_t now = ives_mono_ns();
    if (now - rt->last_check_ns < RT_CHECK_NS)
        return 0;
    rt->last_check_ns = now;
    if (lab_poll_status(l, err) < 0)
        return lab_signal_follows() ? IVES_RC_STOPPED : -1;
    if (rt_clock_tick(l, err) < 0)
        return -1;
    return rt_watch_writers(l, false, err);
}

/* Waits on the status until done(l, run) holds, failing on a peer's end,
 * a signal or the timeout; `what` names what is awaited. */
static bool rt_armed(const struct ives_lab *l, enum ives_service s, uint32_t run);

static int rt_wait_status(struct ives_lab *l, uint32_t run, bool (*done)(const struct ives_lab *, uint32_t),
                          const char *what, struct ives_err *err)
{
    const double deadline = ives_clock_s() + l->o.timeout_s;
    for (;;) {
        if (lab_signalled())
            return IVES_RC_STOPPED;
        if (lab_poll_status(l, err) < 0)
            return lab_signal_follows() ? IVES_RC_STOPPED : -1;
        if (l->rt) {
            pthread_mutex_lock(&l->rt->lock);
            const bool failed = l->rt->failed;
            if (failed)
                *err = l->rt->err;
            pthread_mutex_unlock(&l->rt->lock);
            if (failed)
                return -1;
        }
        /* a controller lost before it armed is not waited for */
        if (l->rt && rt_watch_writers(l, true, err) < 0)
            return -1;
        if (done(l, run))
            return 0;
        if (ives_clock_s() > deadline) {
            ives_err_set(err, "start of run %u: after %g s still waiting for %s", (unsigned)run, l->o.timeout_s,
                         what);
            /* owed to the one still silent: the plant's START, or the first
             * service the plant waits for that has not armed */
            if (l->self != IVES_S_PLANT)
                return lab_blame(err, IVES_S_PLANT);
            for (int s = 0; s < IVES_NSERVICES; s++)
                if (s != (int)l->self && !rt_armed(l, (enum ives_service)s, run))
                    return lab_blame(err, (enum ives_service)s);
            return -1;
        }
        dds_return_t rc = dds_waitset_wait(l->status_waitset, NULL, 0, DDS_MSECS(10));
        if (rc < 0)
            return ives_err_set(err, "dds_waitset_wait: %s", dds_strretcode(rc));
    }
}

static bool rt_armed(const struct ives_lab *l, enum ives_service s, uint32_t run)
{
    return l->rt->lost[s] || (l->peer_state[s] == ives_SERVICE_ARMED && l->peer_run[s] == run);
}

static bool rt_all_armed(const struct ives_lab *l, uint32_t run)
{
    for (int s = 0; s < IVES_NSERVICES; s++)
        if (s != (int)l->self && !rt_armed(l, (enum ives_service)s, run))
            return false;
    return true;
}

static bool rt_started(const struct ives_lab *l, uint32_t run)
{
    return l->peer_state[IVES_S_PLANT] == ives_SERVICE_START && l->peer_run[IVES_S_PLANT] == run;
}

ives_return_t ives_lab_rt_arm(struct ives_lab *l, uint32_t run, int64_t *t0_ns, struct ives_err *err)
{
    l->run_index = run;
    /* the clock first: the plant's START is on its clock */
    int rc = rt_clock_estimate(l, err);
    if (rc != 0)
        return rc;
    if (lab_status_put(l, ives_SERVICE_ARMED, 0, NULL, -1, err) < 0)
        return -1;
    if (l->self == IVES_S_PLANT) {
        rc = rt_wait_status(l, run, rt_all_armed, "ARMED from every service", err);
        if (rc != 0)
            return rc;
        /* far enough ahead for every process to hear of it and sleep to it */
        *t0_ns = ives_mono_ns() + (int64_t)llround(l->rt->s->realtime.start_lead_ms * 1e6);
        return lab_status_put(l, ives_SERVICE_START, *t0_ns, NULL, -1, err);
    }
    rc = rt_wait_status(l, run, rt_started, "the plant's START", err);
    if (rc != 0)
        return rc;
    *t0_ns = l->peer_start_ns[IVES_S_PLANT];
    return 0;
}
