/*
 * ives_rt: the lab in real time (docs/architecture.md, "Real time").
 *
 *  - Reception. A thread per process takes every sample the moment it
 *    arrives (a waitset over the process's readers), stamps its arrival on
 *    CLOCK_MONOTONIC, draws the latency the scenario injects on its link,
 *    and holds it until its wall stamp plus that delay. Then it hands it
 *    over as the topic's newest sample. A sample released after a newer one
 *    (jitter can reorder) is counted and not used. The samples stamped 0,
 *    with which every run starts as in lockstep, are not delayed.
 *  - Reading. A service takes the newest sample when its period comes, and
 *    never waits for one; the age of what it gets, against the staleness
 *    bound of its link, is counted. A command's age runs from the state it
 *    was computed from. On a physics link (the couplings inside the car:
 *    road -> tire, plant -> srm and tire, srm and tire -> plant), an input
 *    stale for more than realtime.max_stale_periods consecutive periods of
 *    its producer is a physics outage: its windows go into the statistics,
 *    and the recorder does not trust the run.
 *  - The start of a run: every service announces ARMED once its samples
 *    stamped 0 are out; the plant then chooses the common start and
 *    announces it (START, with the instant).
 *  - Losing the controller is survived (the plant runs passive without its
 *    commands, services/plant/main.c): its writer's liveliness is watched as
 *    any other's, and after the same grace it is taken for lost, once and
 *    for the rest of the lab run. The start barrier and the recorder then
 *    stop waiting for it; every other producer's loss still stops the lab.
 *  - Statistics: every service sends, at the end of each run, its pacing
 *    (deadline misses, overruns, wake-up jitter) and, per input, its counts
 *    and latency histograms, to the recorder.
 * Units: ns on CLOCK_MONOTONIC (the one clock every process on a host
 * shares), ms in the scenario.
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
#include "ives_lab_topics.h"
#include "ives_pace.h"
#include "ives_rng.h"
#include "ives_scenario.h"
#include "ives_seq.h"

/* Samples held for their injected delay, per link, at most: beyond, the
 * oldest held sample is dropped and counted as lost. */
#define RT_PENDING_MAX 4096
/* Physics outages logged per input and run; later ones are counted only. */
#define RT_OUTAGES_LOGGED 10
/* Status, liveliness and receive errors are looked at this often while running. */
#define RT_CHECK_NS DDS_MSECS(20)

/* Whether the lab survives the loss of topic t's producer in real time: the
 * controller's (the plant then runs passive). */
static bool rt_survivable(enum ives_topic t)
{
    return t == IVES_T_CONTROL;
}

struct rt_held {
    int64_t release_ns;
    int64_t inject_ns;               /* the delay injected on it */
    uint32_t run_index;
    int64_t t_ns;
    uint64_t seq;
    struct ives_lab_meta meta;
    void *mem;
};

struct rt_input {
    bool active;                     /* this process reads the topic (and is not the recorder) */
    struct ives_link_latency lat;    /* injected on this link */
    double extra_ms;                 /* the run's tau, on the control link */
    int64_t period_bound_ns;         /* realtime.stale_periods of the producer's period */
    bool physics;                    /* a coupling inside the car: its staleness is a physics outage */
    int64_t outage_bound_ns;         /* realtime.max_stale_periods of the producer's period: stale
                                        for longer is a physics outage */
    struct ives_rng rng;
    /* the receive thread's own */
    struct rt_held *held;            /* sorted by release time */
    size_t n_held, cap_held;
    struct lab_pool pool;
    struct ives_seq seq;             /* from the first number seen: a run's start sample went the lockstep way */
    /* shared under lab_rt.lock */
    bool have;                       /* newest: a sample handed over */
    struct rt_held newest;
    uint64_t received, lost, injected_lost, stale, reordered;
    struct ives_hist arrival, release;
    bool stale_episode;              /* in a stale episode: logged at its start */
    /* physics outages of the run (the reading thread's, read at the run's end under the lock) */
    bool in_outage;
    int64_t outage_from_ns;          /* simulation time the current one began */
    int64_t last_use_ns;             /* simulation time of the last use */
    uint32_t outages;
    int64_t outage_start_ns, outage_ns, outage_total_ns; /* the longest: its start and length; all */
    /* the service's copy */
    void *copy;
    uint64_t copy_seq;
    bool copy_valid;
    struct ives_lab_meta copy_meta;
    int64_t copy_t_ns;
    int64_t copy_inject_ns;
};

struct lab_rt {
    pthread_t thread;
    bool thread_started;
    atomic_bool stop;
    pthread_mutex_t lock;
    pthread_cond_t handed;           /* a sample was handed over */
    dds_entity_t waitset;
    uint32_t run;
    struct rt_input in[IVES_NTOPICS];
    bool failed;                     /* the receive thread's first error, in err */
    struct ives_err err;
    const struct ives_scenario *s;   /* the service's, alive as long as the lab */
    char sched[96];
    int64_t last_check_ns;
    int64_t dead_since_ns[IVES_NTOPICS];     /* when an input's writer was last seen gone, 0: alive */
    bool lost[IVES_NSERVICES];               /* a producer whose loss is survived, taken for lost */
    uint64_t published_at_begin[IVES_NTOPICS];
    /* the recorder's pump */
    void *mem[IVES_NTOPICS];
    struct ives_lab_run_stats stats;
    struct ives_hist stats_hist[3 + 2 * IVES_NTOPICS];
};

/* Receive thread -------------------------------------------------------- */

static void rt_fail(struct lab_rt *rt, const struct ives_err *err)
{
    pthread_mutex_lock(&rt->lock);
    if (!rt->failed) {
        rt->failed = true;
        rt->err = *err;
    }
    pthread_cond_broadcast(&rt->handed);
    pthread_mutex_unlock(&rt->lock);
}

/* Hands a held sample over as the topic's newest (under the lock). */
static void rt_hand_over(struct lab_rt *rt, struct rt_input *in, struct rt_held *h, int64_t now_ns)
{
    h->meta.release_ns = now_ns;
    if (h->t_ns > 0 && h->run_index == rt->run)
        ives_hist_add(&in->release, now_ns - h->meta.wall_ns);
    bool newer = !in->have || h->run_index > in->newest.run_index ||
                 (h->run_index == in->newest.run_index && h->seq > in->newest.seq);
    if (!newer) {
        if (h->run_index == rt->run)
            in->reordered++;
        lab_pool_put(&in->pool, h->mem);
        return;
    }
    if (in->have)
        lab_pool_put(&in->pool, in->newest.mem);
    in->newest = *h;
    in->have = true;
    pthread_cond_broadcast(&rt->handed);
}

/* Inserts into the held list, kept sorted by release time. */
static int rt_hold(struct rt_input *in, const struct rt_held *h)
{
    if (in->n_held >= RT_PENDING_MAX)
        return -1;
    struct rt_held *p = ives_array_reserve(in->held, &in->cap_held, in->n_held + 1, sizeof *p, 64);
    if (!p)
        return -1;
    in->held = p;
    size_t i = in->n_held;
    while (i > 0 && in->held[i - 1].release_ns > h->release_ns) {
        in->held[i] = in->held[i - 1];
        i--;
    }
    in->held[i] = *h;
    in->n_held++;
    return 0;
}

/* Takes every sample waiting on topic t. */
static int rt_take_topic(struct ives_lab *l, enum ives_topic t, struct ives_err *err)
{
    struct lab_rt *rt = l->rt;
    struct rt_input *in = &rt->in[t];
    const struct ives_topic_info *ti = &ives_topic_table[t];
    for (;;) {
        void *idl = NULL;
        struct lab_header hd;
        ives_return_t rc = lab_take(l, l->in[t].reader, t, &idl, &hd, err);
        if (rc == IVES_RC_NONE)
            return IVES_RC_OK;
        if (rc != IVES_RC_OK)
            return IVES_RC_ERROR;
        int64_t arrival = hd.meta.arrival_ns;
        struct rt_held h = {.run_index = hd.run_index, .t_ns = hd.t_ns, .seq = hd.seq, .meta = hd.meta};
        h.mem = lab_pool_get(&in->pool, ti->mem_size);
        if (!h.mem) {
            rc = ives_err_set(err, "out of memory");
            goto out_return_loan;
        }
        if (ti->to_mem(idl, h.mem, err) < 0) {
            lab_pool_put(&in->pool, h.mem);
            rc = ives_err_prefix(err, "%s sample of run %u at t = %.6f s from the %s: ", ti->name,
                                 (unsigned)h.run_index, h.t_ns * 1e-9, lab_service_name(ti->publisher));
            goto out_return_loan;
        }
        pthread_mutex_lock(&rt->lock);
        uint64_t gap;
        ives_seq_take(&in->seq, h.seq, &gap);
        bool current = h.run_index == rt->run && h.t_ns > 0;
        if (current) {
            in->received++;
            in->lost += gap;
            ives_hist_add(&in->arrival, arrival - h.meta.wall_ns);
        }
        if (h.run_index < rt->run) {
            lab_pool_put(&in->pool, h.mem); /* a straggler of a run that is over */
        } else if (h.t_ns == 0) {
            rt_hand_over(rt, in, &h, arrival); /* the start of a run: as in lockstep */
        } else {
            int64_t d = ives_latency_draw(&in->lat, in->extra_ms, h.t_ns, &in->rng);
            if (d < 0) {
                in->injected_lost++;
                lab_pool_put(&in->pool, h.mem);
            } else {
                h.inject_ns = d;
                h.release_ns = h.meta.wall_ns + d;
                if (h.release_ns <= arrival) {
                    rt_hand_over(rt, in, &h, arrival);
                } else if (rt_hold(in, &h) < 0) {
                    in->lost++;
                    lab_pool_put(&in->pool, h.mem);
                }
            }
        }
        pthread_mutex_unlock(&rt->lock);
    out_return_loan:
        dds_return_loan(l->in[t].reader, &idl, 1);
        if (rc < 0)
            return -1;
    }
}

/* Hands over every held sample that is due; the earliest still held, or INT64_MAX. */
static int64_t rt_release_due(struct lab_rt *rt)
{
    int64_t next = INT64_MAX;
    pthread_mutex_lock(&rt->lock);
    int64_t now = ives_mono_ns();
    for (int t = 0; t < IVES_NTOPICS; t++) {
        struct rt_input *in = &rt->in[t];
        size_t k = 0;
        while (k < in->n_held && in->held[k].release_ns <= now)
            rt_hand_over(rt, in, &in->held[k++], now);
        if (k) {
            memmove(in->held, in->held + k, (in->n_held - k) * sizeof in->held[0]);
            in->n_held -= k;
        }
        if (in->n_held && in->held[0].release_ns < next)
            next = in->held[0].release_ns;
    }
    pthread_mutex_unlock(&rt->lock);
    return next;
}

static void *rt_thread(void *arg)
{
    struct ives_lab *l = arg;
    struct lab_rt *rt = l->rt;
    int64_t next = INT64_MAX;
    while (!atomic_load(&rt->stop)) {
        /* a relative timeout: Cyclone's absolute times are CLOCK_REALTIME */
        int64_t now = ives_mono_ns();
        int64_t wait = next < now + RT_CHECK_NS ? next - now : RT_CHECK_NS;
        dds_return_t w = dds_waitset_wait(rt->waitset, NULL, 0, wait > 0 ? wait : 0);
        struct ives_err err = {{0}, 0};
        if (w < 0) {
            ives_err_set(&err, "dds_waitset_wait: %s", dds_strretcode(w));
            rt_fail(rt, &err);
            return NULL;
        }
        for (int t = 0; t < IVES_NTOPICS; t++) {
            if (rt->in[t].active && rt_take_topic(l, (enum ives_topic)t, &err) < 0) {
                rt_fail(rt, &err);
                return NULL;
            }
        }
        next = rt_release_due(rt);
    }
    return NULL;
}

/* Setup and teardown ------------------------------------------------------ */

void ives_lab_rt_schedule(const struct ives_realtime_params *p, char *buf, size_t len)
{
    /* the kernel's default 50 us of timer slack would be most of the wake-up
     * jitter; every thread created after this inherits it */
    (void)prctl(PR_SET_TIMERSLACK, 1000UL, 0UL, 0UL, 0UL);
    size_t n;
    if (p->sched_fifo > 0) {
        struct sched_param sp = {.sched_priority = p->sched_fifo};
        int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
        n = (size_t)snprintf(buf, len, e == 0 ? "SCHED_FIFO %d" : "SCHED_OTHER (SCHED_FIFO %d refused: %s)",
                             p->sched_fifo, strerror(e));
    } else {
        n = (size_t)snprintf(buf, len, "SCHED_OTHER");
    }
    if (p->lock_memory && n < len) {
        if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0)
            snprintf(buf + n, len - n, ", memory locked");
        else
            snprintf(buf + n, len - n, ", memory not locked (%s)", strerror(errno));
    }
}

static void lab_rt_stop(struct ives_lab *l);
static void lab_rt_free(struct ives_lab *l);
static const struct lab_rt_ops rt_ops = {.stop = lab_rt_stop, .free = lab_rt_free};

int ives_lab_rt_start(struct ives_lab *l, const struct ives_scenario *s, const char *sched, struct ives_err *err)
{
    struct lab_rt *rt = calloc(1, sizeof *rt);
    if (!rt)
        return ives_err_set(err, "out of memory");
    l->rt = rt;
    l->rt_ops = &rt_ops;
    pthread_mutex_init(&rt->lock, NULL);
    pthread_cond_init(&rt->handed, NULL);
    rt->s = s;
    const int64_t h_ns = ives_exchange_ns(s);
    for (int t = 0; t < IVES_NTOPICS; t++) {
        struct rt_input *in = &rt->in[t];
        in->active = l->in[t].reader > 0 && l->self != IVES_S_RECORDER;
        in->lat = s->latency.link[t];
        in->seq.from_first = true;
        int64_t period = ives_service_period_steps(s, ives_topic_publisher((enum ives_topic)t)) * h_ns;
        in->period_bound_ns = (int64_t)llround(s->realtime.stale_periods * (double)period);
        in->physics = in->active && ives_link_is_physics((enum ives_topic)t, l->self);
        in->outage_bound_ns = (int64_t)s->realtime.max_stale_periods * period;
        if (l->in[t].reader > 0 && l->self == IVES_S_RECORDER) {
            rt->mem[t] = malloc(ives_topic_table[t].mem_size);
            if (!rt->mem[t])
                return ives_err_set(err, "out of memory");
        }
        if (in->active) {
            in->copy = malloc(ives_topic_table[t].mem_size);
            if (!in->copy)
                return ives_err_set(err, "out of memory");
        }
    }
    for (size_t i = 0; i < sizeof rt->stats_hist / sizeof rt->stats_hist[0]; i++)
        ives_hist_reset(&rt->stats_hist[i]);
    snprintf(rt->sched, sizeof rt->sched, "%s", sched);
    if (l->self == IVES_S_RECORDER)
        return 0;
    rt->waitset = dds_create_waitset(l->participant);
    DDS_CHECK(rt->waitset, "dds_create_waitset");
    for (int t = 0; t < IVES_NTOPICS; t++)
        if (rt->in[t].active)
            DDS_CHECK(dds_waitset_attach(rt->waitset, l->in[t].readcond, t), "dds_waitset_attach");
    if (pthread_create(&rt->thread, NULL, rt_thread, l) != 0)
        return ives_err_set(err, "cannot start the receive thread");
    rt->thread_started = true;
    return 0;
}

const char *ives_lab_rt_sched(const struct ives_lab *l)
{
    return l->rt ? l->rt->sched : "lockstep";
}

static void lab_rt_stop(struct ives_lab *l)
{
    struct lab_rt *rt = l->rt;
    if (!rt || !rt->thread_started)
        return;
    atomic_store(&rt->stop, true);
    pthread_join(rt->thread, NULL);
    rt->thread_started = false;
}

static void lab_rt_free(struct ives_lab *l)
{
    struct lab_rt *rt = l->rt;
    if (!rt)
        return;
    lab_rt_stop(l);
    for (int t = 0; t < IVES_NTOPICS; t++) {
        struct rt_input *in = &rt->in[t];
        for (size_t i = 0; i < in->n_held; i++)
            free(in->held[i].mem);
        lab_pool_free(&in->pool);
        if (in->have)
            free(in->newest.mem);
        free(in->held);
        free(in->copy);
        free(rt->mem[t]);
    }
    pthread_cond_destroy(&rt->handed);
    pthread_mutex_destroy(&rt->lock);
    free(rt);
    l->rt = NULL;
}

/* Runs ---------------------------------------------------------------------- */

ives_return_t ives_lab_rt_run_begin(struct ives_lab *l, uint32_t run, double extra_control_ms, struct ives_err *err)
{
    struct lab_rt *rt = l->rt;
    if (!rt)
        return ives_err_set(err, "the real-time layer is not started");
    pthread_mutex_lock(&rt->lock);
    rt->run = run;
    for (int t = 0; t < IVES_NTOPICS; t++) {
        struct rt_input *in = &rt->in[t];
        in->received = in->lost = in->injected_lost = in->stale = in->reordered = 0;
        ives_hist_reset(&in->arrival);
        ives_hist_reset(&in->release);
        in->stale_episode = false;
        in->in_outage = false;
        in->outages = 0;
        in->outage_start_ns = -1;
        in->outage_ns = in->outage_total_ns = in->last_use_ns = 0;
        in->copy_valid = false;
        in->extra_ms = t == IVES_T_CONTROL ? extra_control_ms : 0.0;
        ives_rng_seed(&in->rng, ives_latency_seed(rt->s, t, (int)l->self, run));
    }
    for (int t = 0; t < IVES_NTOPICS; t++)
        rt->published_at_begin[t] = l->out[t].seq;
    pthread_mutex_unlock(&rt->lock);
    l->run_index = run;
    l->t_ns = 0;
    return 0;
}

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
static void rt_physics_close(struct rt_input *in)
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
    return rt_watch_writers(l, false, err);
}

/* Waits on the status until done(l, run) holds, failing on a peer's end,
 * a signal or the timeout; `what` names what is awaited. */
static int rt_wait_status(struct ives_lab *l, uint32_t run, bool (*done)(const struct ives_lab *, uint32_t),
                          const char *what, struct ives_err *err)
{
    const double deadline = ives_clock_s() + l->o.timeout_s;
    for (;;) {
        if (lab_signalled())
            return IVES_RC_STOPPED;
        if (lab_poll_status(l, err) < 0)
            return lab_signal_follows() ? IVES_RC_STOPPED : -1;
        if (l->rt && l->rt->failed) {
            *err = l->rt->err;
            return -1;
        }
        /* a controller lost before it armed is not waited for */
        if (l->rt && rt_watch_writers(l, true, err) < 0)
            return -1;
        if (done(l, run))
            return 0;
        if (ives_clock_s() > deadline)
            return ives_err_set(err, "start of run %u: after %g s still waiting for %s", (unsigned)run,
                                l->o.timeout_s, what);
        dds_return_t rc = dds_waitset_wait(l->status_waitset, NULL, 0, DDS_MSECS(10));
        if (rc < 0)
            return ives_err_set(err, "dds_waitset_wait: %s", dds_strretcode(rc));
    }
}

static bool rt_all_armed(const struct ives_lab *l, uint32_t run)
{
    for (int s = 0; s < IVES_NSERVICES; s++)
        if (s != (int)l->self && !l->rt->lost[s] && !(l->peer_state[s] == ives_SERVICE_ARMED && l->peer_run[s] == run))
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
    if (lab_status_put(l, ives_SERVICE_ARMED, 0, NULL, -1, err) < 0)
        return -1;
    int rc;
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

/* One sample or statistics from any reader that has one; 1 when ev is filled. */
/* The next sample or statistics waiting, into ev: IVES_RC_OK, IVES_RC_NONE
 * when nothing waits, or IVES_RC_ERROR. */
static ives_return_t rt_pump_once(struct ives_lab *l, struct ives_lab_event *ev, struct ives_err *err)
{
    struct lab_rt *rt = l->rt;
    for (int t = 0; t < IVES_NTOPICS; t++) {
        if (l->in[t].reader <= 0)
            continue;
        const struct ives_topic_info *ti = &ives_topic_table[t];
        void *idl = NULL;
        struct lab_header h;
        ives_return_t rc = lab_take(l, l->in[t].reader, (enum ives_topic)t, &idl, &h, err);
        if (rc == IVES_RC_NONE)
            continue;
        if (rc != IVES_RC_OK)
            return IVES_RC_ERROR;
        memset(ev, 0, sizeof *ev);
        ev->kind = IVES_LAB_EV_SAMPLE;
        ev->topic = (enum ives_topic)t;
        ev->run_index = h.run_index;
        ev->t_ns = h.t_ns;
        ev->seq = h.seq;
        ev->meta = h.meta;
        if (ti->to_mem(idl, rt->mem[t], err) < 0)
            rc = ives_err_prefix(err, "%s sample of run %u at t = %.6f s from the %s: ", ti->name,
                                 (unsigned)ev->run_index, ev->t_ns * 1e-9, lab_service_name(ti->publisher));
        else
            lab_count_seq(&l->in[t], ev->seq);
        ev->sample = rt->mem[t];
        dds_return_loan(l->in[t].reader, &idl, 1);
        return rc;
    }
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
        for (int t = 0; t < IVES_NTOPICS; t++)
            if (l->in[t].reader > 0)
                DDS_CHECK(dds_waitset_attach(rt->waitset, l->in[t].readcond, t), "dds_waitset_attach");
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
