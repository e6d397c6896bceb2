/*
 * ives_rt: the lab in real time (docs/architecture.md, "Real time"): this
 * file's own job is reception (the receive thread, injection), the setup
 * and teardown, and each run's beginning; reading is ives_rt_read.c, the
 * peers' liveliness and the start barrier ives_rt_barrier.c, the statistics
 * and the recorder's pump ives_rt_stats.c (shared: ives_rt_node.h). The
 * whole:
 *
 *  - Reception. Every sample is taken where it arrives: in Cyclone's
 *    receive thread, by the reader's on_data_available listener, with no
 *    thread of ours woken for it. It is stamped there on CLOCK_MONOTONIC,
 *    the latency the scenario injects on its link is drawn, and it is
 *    handed over as the topic's newest sample at once, or held until its
 *    wall stamp plus that delay, when a release thread (asleep while
 *    nothing is held) hands it over. A sample released after a newer one
 *    (jitter can reorder) is counted and not used. The samples stamped 0,
 *    with which every run starts as in lockstep, are not delayed. The
 *    readers are KEEP_LAST in real time, so nothing done in the listener
 *    can block a writer. The recorder's listeners queue each sample, so
 *    stamped, for its pump, which empties the queue when it wakes: for a
 *    run's statistics, or every RT_CHECK_NS (ives_rt_stats.c).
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
 *    commands, services/plant/plant_service.c): its writer's liveliness is watched as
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
#include "ives_rt_node.h"
#include "ives_lab_topics.h"
#include "ives_pace.h"
#include "ives_rng.h"
#include "ives_scenario.h"
#include "ives_seq.h"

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
        /* the pool is shared with the release thread's hand-overs */
        pthread_mutex_lock(&rt->lock);
        h.mem = lab_pool_get(&in->pool, ti->mem_size);
        pthread_mutex_unlock(&rt->lock);
        if (!h.mem) {
            rc = ives_err_set(err, "out of memory");
            goto out_return_loan;
        }
        if (ti->to_mem(idl, h.mem, err) < 0) {
            pthread_mutex_lock(&rt->lock);
            lab_pool_put(&in->pool, h.mem);
            pthread_mutex_unlock(&rt->lock);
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
                } else {
                    pthread_cond_signal(&rt->held);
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

/* Hands over every held sample that is due; the earliest still held, or
 * INT64_MAX. Under rt->lock. */
static int64_t rt_release_due_locked(struct lab_rt *rt)
{
    int64_t next = INT64_MAX;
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
    return next;
}

/* The release thread: asleep until the earliest held sample is due, or a
 * sample is held, or the lab stops. */
static void *rt_thread(void *arg)
{
    struct ives_lab *l = arg;
    struct lab_rt *rt = l->rt;
    pthread_mutex_lock(&rt->lock);
    while (!atomic_load(&rt->stop)) {
        int64_t next = rt_release_due_locked(rt);
        /* nothing held: a long sleep, which a held sample or the stop ends */
        int64_t until = ives_clock_to_monotonic_ns(next != INT64_MAX ? next : ives_mono_ns() + DDS_SECS(1));
        struct timespec ts = {.tv_sec = (time_t)(until / 1000000000), .tv_nsec = (long)(until % 1000000000)};
        pthread_cond_timedwait(&rt->held, &rt->lock, &ts);
    }
    pthread_mutex_unlock(&rt->lock);
    return NULL;
}

/* on_data_available of an input's reader, in Cyclone's receive thread. */
static void rt_on_data_available(dds_entity_t reader, void *arg)
{
    (void)reader;
    const struct rt_listen *a = arg;
    struct lab_rt *rt = a->l->rt;
    struct ives_err err = {{0}, 0};
    pthread_mutex_lock(&rt->take_lock[a->t]);
    int rc = atomic_load(&rt->stop) ? 0 : rt_take_topic(a->l, a->t, &err);
    pthread_mutex_unlock(&rt->take_lock[a->t]);
    if (rc < 0)
        rt_fail(rt, &err);
}

/* Takes every sample waiting in the batches of one of the recorder's
 * copies into its queue, stamped where its batch arrived; a sample that
 * cannot be decoded fails the lab (rt_check reports it). */
static void rt_record_on_data_available(dds_entity_t reader, void *arg)
{
    const struct rt_listen *a = arg;
    struct ives_lab *l = a->l;
    struct lab_rt *rt = l->rt;
    const enum ives_topic t = a->t;
    const struct ives_topic_info *ti = &ives_topic_table[t];
    struct ives_err err = {{0}, 0};
    (void)reader;
    pthread_mutex_lock(&rt->take_lock[t]);
    while (!atomic_load(&rt->stop)) {
        const void *idl = NULL;
        struct lab_header h;
        ives_return_t rc = lab_take_copy(l, t, &idl, &h, &err);
        if (rc == IVES_RC_NONE)
            break;
        if (rc != IVES_RC_OK)
            goto out_fail;
        pthread_mutex_lock(&rt->lock);
        void *mem = lab_pool_get(&rt->in[t].pool, ti->mem_size);
        pthread_mutex_unlock(&rt->lock);
        if (!mem) {
            ives_err_set(&err, "out of memory");
            goto out_put_mem;
        }
        if (ti->to_mem(idl, mem, &err) < 0) {
            ives_err_prefix(&err, "%s sample of run %u at t = %.6f s from the %s: ", ti->name, (unsigned)h.run_index,
                            h.t_ns * 1e-9, lab_service_name(ti->publisher));
            goto out_put_mem;
        }
        /* room and place in one hold of the lock: the listeners of other
         * topics run in other receive threads, and append too */
        pthread_mutex_lock(&rt->lock);
        struct rt_record *q = ives_array_reserve(rt->rq, &rt->rq_cap, rt->rq_n + 1, sizeof *q, 64);
        if (q) {
            rt->rq = q;
            rt->rq[rt->rq_n++] = (struct rt_record){.topic = t, .h = h, .mem = mem};
        } else {
            lab_pool_put(&rt->in[t].pool, mem);
        }
        pthread_mutex_unlock(&rt->lock);
        if (!q) {
            ives_err_set(&err, "out of memory");
            goto out_fail;
        }
        continue;
    out_put_mem:
        pthread_mutex_lock(&rt->lock);
        lab_pool_put(&rt->in[t].pool, mem);
        pthread_mutex_unlock(&rt->lock);
        goto out_fail;
    }
    pthread_mutex_unlock(&rt->take_lock[t]);
    return;
out_fail:
    pthread_mutex_unlock(&rt->take_lock[t]);
    rt_fail(rt, &err);
}

static void rt_record_free(struct lab_rt *rt)
{
    for (size_t i = rt->rq_head; i < rt->rq_n; i++)
        free(rt->rq[i].mem);
    free(rt->rq);
    rt->rq = NULL;
    rt->rq_head = rt->rq_n = rt->rq_cap = 0;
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
    pthread_condattr_t ca;
    pthread_condattr_init(&ca);
    pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
    pthread_cond_init(&rt->held, &ca);
    pthread_condattr_destroy(&ca);
    for (int t = 0; t < IVES_NTOPICS; t++)
        pthread_mutex_init(&rt->take_lock[t], NULL);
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
    const bool recorder = l->self == IVES_S_RECORDER;
    if (!recorder) {
        if (pthread_create(&rt->thread, NULL, rt_thread, l) != 0)
            return ives_err_set(err, "cannot start the release thread");
        rt->thread_started = true;
    }
    dds_listener_t *ls = dds_create_listener(NULL);
    if (!ls)
        return ives_err_set(err, "out of memory");
    for (int t = 0; t < IVES_NTOPICS; t++) {
        if (!rt->in[t].active && !(recorder && l->in[t].reader > 0))
            continue;
        rt->listen[t] = (struct rt_listen){.l = l, .t = (enum ives_topic)t};
        dds_lset_data_available_arg(ls, recorder ? rt_record_on_data_available : rt_on_data_available,
                                    &rt->listen[t], true);
        dds_return_t rc = dds_set_listener(l->in[t].reader, ls);
        if (rc < 0) {
            dds_delete_listener(ls);
            return ives_err_set(err, "dds_set_listener %s: %s", ives_topic_table[t].name, dds_strretcode(rc));
        }
        rt->listening[t] = true;
        /* what arrived before the listener was set calls no listener */
        if (recorder) {
            rt_record_on_data_available(l->in[t].reader, &rt->listen[t]);
        } else {
            pthread_mutex_lock(&rt->take_lock[t]);
            int rc = rt_take_topic(l, (enum ives_topic)t, err);
            pthread_mutex_unlock(&rt->take_lock[t]);
            if (rc < 0) {
                dds_delete_listener(ls);
                return IVES_RC_ERROR;
            }
        }
    }
    dds_delete_listener(ls);
    return rt_clock_start(l, err);
}


static void lab_rt_stop(struct ives_lab *l)
{
    struct lab_rt *rt = l->rt;
    if (!rt)
        return;
    atomic_store(&rt->stop, true);
    rt_clock_stop(l);
    /* dds_set_listener returns once no call of the listener is under way */
    for (int t = 0; t < IVES_NTOPICS; t++)
        if (rt->listening[t]) {
            (void)dds_set_listener(l->in[t].reader, NULL);
            rt->listening[t] = false;
        }
    if (!rt->thread_started)
        return;
    pthread_mutex_lock(&rt->lock);
    pthread_cond_signal(&rt->held);
    pthread_mutex_unlock(&rt->lock);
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
    rt_record_free(rt);
    rt_clock_free(l);
    for (int t = 0; t < IVES_NTOPICS; t++)
        pthread_mutex_destroy(&rt->take_lock[t]);
    pthread_cond_destroy(&rt->held);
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
