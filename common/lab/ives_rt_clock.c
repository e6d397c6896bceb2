/*
 * ives_rt_clock: the lab's clock across hosts in real time (docs/deploying.md,
 * "Clocks"). The plant's host's CLOCK_MONOTONIC is the lab's clock; every
 * other service estimates its host's offset from it over DDS with the
 * four-timestamp exchange of NTP, on the topic ives_clock_probe:
 *
 *   t1  the asker's host clock when it asks       t2  the plant's when it arrives
 *   t4  the asker's host clock when the answer    t3  the plant's when it answers
 *       arrives
 *   theta = ((t2 - t1) + (t3 - t4)) / 2   the plant's clock minus the host's, ns
 *   delta = (t4 - t1) - (t3 - t2)         the round trip on the wire, ns
 *
 * theta is off by at most delta / 2 (whatever the asymmetry of the two
 * paths), so of RT_CLOCK_ANSWERS answers the one with the smallest delta
 * is kept, and delta / 2 is its uncertainty. The estimate is made at the
 * start of each run (before the service arms) and, when it is larger than
 * its uncertainty, applied to the process's clock for the whole run
 * (ives_clock_set_correction_ns), so that its pacing stays steady. Once a
 * second during the run another estimate is made and compared with it: the
 * drift is how much further apart the two are than their error bounds
 * allow (0 when they agree). A process that holds the plant keeps its own
 * clock. Units: ns.
 */
#include <inttypes.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dds/dds.h"
#include "ives.h"
#include "ives_clock.h"
#include "ives_lab_node.h"
#include "ives_lab_qos.h"
#include "ives_rt_node.h"

/* Answers kept per estimate, questions asked for them at most, and how
 * long each question waits for its answer. */
#define RT_CLOCK_ANSWERS 8
#define RT_CLOCK_TRIES 64
#define RT_CLOCK_WAIT_NS DDS_MSECS(25)
#define RT_CLOCK_PERIOD_NS DDS_SECS(1)
#define RT_CLOCK_TAKE 8

/* Two topics of one type, so that no participant reads what it writes: the
 * askers' questions, read by the plant, and the plant's answers. */
const char lab_clock_topic[] = "ives_clock_question";
const char lab_clock_answer_topic[] = "ives_clock_answer";

/* The test-only artificial offset of this process's host clock:
 * IVES_TEST_CLOCK_OFFSET=SERVICE:MS (docs/deploying.md, "Clocks"). Shifts
 * the host clock of a process that holds SERVICE by MS ms. */
static void rt_clock_test_offset(const struct ives_lab *l)
{
    const char *v = getenv("IVES_TEST_CLOCK_OFFSET");
    if (!v)
        return;
    const char *colon = strchr(v, ':');
    const char *name = lab_service_name(l->self);
    if (!colon || (size_t)(colon - v) != strlen(name) || strncmp(v, name, strlen(name)) != 0)
        return;
    char *end = NULL;
    double ms = strtod(colon + 1, &end);
    if (end != colon + 1 && *end == '\0' && ms > -1e6 && ms < 1e6)
        ives_clock_set_host_shift_ns((int64_t)(ms * 1e6));
}

int lab_clock_create(struct ives_lab *l, struct ives_err *err)
{
    rt_clock_test_offset(l);
    dds_qos_t *q = lab_qos(DDS_HISTORY_KEEP_LAST, 16, DDS_DURABILITY_VOLATILE);
    const bool plant = l->self == IVES_S_PLANT;
    dds_entity_t question = dds_create_topic(l->participant, &ives_ClockProbe_desc, lab_clock_topic, q, NULL);
    dds_entity_t answer = dds_create_topic(l->participant, &ives_ClockProbe_desc, lab_clock_answer_topic, q, NULL);
    if (question >= 0 && answer >= 0) {
        l->clock_writer = dds_create_writer(l->publisher, plant ? answer : question, q, NULL);
        l->clock_reader = dds_create_reader(l->subscriber, plant ? question : answer, q, NULL);
    }
    dds_delete_qos(q);
    dds_return_t bad = question < 0 ? question : answer < 0 ? answer : l->clock_writer < 0 ? l->clock_writer
                                                                                       : l->clock_reader;
    if (bad < 0)
        return ives_err_set(err, "the clock topics %s and %s: %s", lab_clock_topic, lab_clock_answer_topic,
                            dds_strretcode(bad));
    return 0;
}

/* What a listener does with each valid sample it took; arrived: when. */
typedef void rt_clock_sample_fn(struct ives_lab *l, dds_entity_t reader, ives_ClockProbe *p,
                                const dds_sample_info_t *info, int64_t arrived);

/* Takes every sample waiting on reader, in batches, and hands each valid one
 * of this run to fn, stamped on the host clock as the batch was taken. */
static void rt_clock_take(struct ives_lab *l, dds_entity_t reader, rt_clock_sample_fn *fn)
{
    ives_ClockProbe buf[RT_CLOCK_TAKE];
    void *ptrs[RT_CLOCK_TAKE];
    dds_sample_info_t info[RT_CLOCK_TAKE];
    for (int i = 0; i < RT_CLOCK_TAKE; i++)
        ptrs[i] = &buf[i];
    for (;;) {
        dds_return_t n = dds_take(reader, ptrs, info, RT_CLOCK_TAKE, RT_CLOCK_TAKE);
        const int64_t arrived = ives_host_ns();
        if (n <= 0)
            return;
        for (dds_return_t i = 0; i < n; i++)
            if (info[i].valid_data && strcmp(buf[i].run_id, l->o.run_id) == 0)
                fn(l, reader, &buf[i], &info[i], arrived);
    }
}

/* The plant: answers a question (t2: when it arrived). */
static void rt_clock_answer(struct ives_lab *l, dds_entity_t reader, ives_ClockProbe *p,
                            const dds_sample_info_t *info, int64_t t2)
{
    (void)reader;
    (void)info;
    if (p->reply)
        return;
    p->reply = true;
    p->t2_ns = t2;
    p->t3_ns = ives_host_ns();
    (void)dds_write(l->clock_writer, p);   /* a lost answer is asked again */
}

/* An asker: an answer to its own question, from the plant's pinned
 * participant (t4: when it arrived). */
static void rt_clock_heard(struct ives_lab *l, dds_entity_t reader, ives_ClockProbe *p,
                           const dds_sample_info_t *info, int64_t t4)
{
    struct lab_rt *rt = l->rt;
    struct rt_clock *k = &rt->clock;
    if (!p->reply || strcmp(p->service, lab_service_name(l->self)) != 0 ||
        !lab_pin_writer_is(l, reader, info->publication_handle, IVES_S_PLANT))
        return;
    const int64_t theta = ((p->t2_ns - p->t1_ns) + (p->t3_ns - t4)) / 2;
    const int64_t delta = (t4 - p->t1_ns) - (p->t3_ns - p->t2_ns);
    if (delta < 0)
        return;
    pthread_mutex_lock(&rt->lock);
    if (p->seq == k->waiting_seq && p->t1_ns == k->waiting_t1) {
        k->got = true;
        k->got_theta = theta;
        k->got_delta = delta;
        pthread_cond_signal(&k->answered);
    } else if (p->seq == k->periodic_seq && p->t1_ns == k->periodic_t1 && k->known) {
        /* the distance beyond what the two estimates' error bounds allow:
         * a drift that is shown, not one round trip's noise */
        int64_t d = (-theta) - k->offset_ns;
        if (d < 0)
            d = -d;
        d -= delta / 2 + k->uncertainty_ns;
        k->probes++;
        if (d > k->drift_ns)
            k->drift_ns = d;
        k->periodic_seq = UINT64_MAX;
    }
    pthread_mutex_unlock(&rt->lock);
}

/* The listeners, in Cyclone's receive thread: the plant's on the questions,
 * the others' on the answers. */
static void rt_clock_on_question(dds_entity_t reader, void *arg)
{
    rt_clock_take(arg, reader, rt_clock_answer);
}

static void rt_clock_on_answer(dds_entity_t reader, void *arg)
{
    rt_clock_take(arg, reader, rt_clock_heard);
}

int rt_clock_start(struct ives_lab *l, struct ives_err *err)
{
    struct rt_clock *k = &l->rt->clock;
    k->waiting_seq = k->periodic_seq = UINT64_MAX;
    pthread_condattr_t ca;
    pthread_condattr_init(&ca);
    pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
    pthread_cond_init(&k->answered, &ca);
    pthread_condattr_destroy(&ca);
    k->cond_made = true;
    if (l->self == IVES_S_PLANT) {
        /* this process's clock is the lab's */
        ives_clock_hold_reference();
        k->known = true;
    }
    dds_listener_t *ls = dds_create_listener(NULL);
    if (!ls)
        return ives_err_set(err, "out of memory");
    dds_lset_data_available_arg(ls, l->self == IVES_S_PLANT ? rt_clock_on_question : rt_clock_on_answer, l, true);
    dds_return_t rc = dds_set_listener(l->clock_reader, ls);
    dds_delete_listener(ls);
    if (rc < 0)
        return ives_err_set(err, "dds_set_listener %s: %s", lab_clock_topic, dds_strretcode(rc));
    k->listening = true;
    if (l->self == IVES_S_PLANT)
        rt_clock_on_question(l->clock_reader, l);  /* what came before the listener */
    return 0;
}

void rt_clock_stop(struct ives_lab *l)
{
    struct rt_clock *k = &l->rt->clock;
    if (k->listening) {
        (void)dds_set_listener(l->clock_reader, NULL);
        k->listening = false;
    }
}

void rt_clock_free(struct ives_lab *l)
{
    struct rt_clock *k = &l->rt->clock;
    if (k->cond_made)
        pthread_cond_destroy(&k->answered);
    k->cond_made = false;
}

static int rt_clock_ask(struct ives_lab *l, uint64_t seq, int64_t t1, struct ives_err *err)
{
    ives_ClockProbe p;
    memset(&p, 0, sizeof p);
    snprintf(p.run_id, sizeof p.run_id, "%s", l->o.run_id);
    snprintf(p.service, sizeof p.service, "%s", lab_service_name(l->self));
    p.seq = seq;
    p.t1_ns = t1;
    dds_return_t rc = dds_write(l->clock_writer, &p);
    if (rc < 0)
        return ives_err_set(err, "writing a clock probe: %s", dds_strretcode(rc));
    return 0;
}

ives_return_t rt_clock_estimate(struct ives_lab *l, struct ives_err *err)
{
    struct lab_rt *rt = l->rt;
    struct rt_clock *k = &rt->clock;
    if (l->self == IVES_S_PLANT)
        return 0;
    int answers = 0;
    int64_t best_theta = 0, best_delta = INT64_MAX;
    for (int tries = 0; tries < RT_CLOCK_TRIES && answers < RT_CLOCK_ANSWERS; tries++) {
        if (lab_signalled())
            return IVES_RC_STOPPED;
        pthread_mutex_lock(&rt->lock);
        uint64_t seq = k->seq++;
        int64_t t1 = ives_host_ns();
        k->waiting_seq = seq;
        k->waiting_t1 = t1;
        k->got = false;
        pthread_mutex_unlock(&rt->lock);
        if (rt_clock_ask(l, seq, t1, err) < 0)
            return -1;
        struct timespec now;
        clock_gettime(CLOCK_MONOTONIC, &now);
        int64_t until = (int64_t)now.tv_sec * 1000000000 + now.tv_nsec + RT_CLOCK_WAIT_NS;
        struct timespec ts = {.tv_sec = (time_t)(until / 1000000000), .tv_nsec = (long)(until % 1000000000)};
        pthread_mutex_lock(&rt->lock);
        while (!k->got && pthread_cond_timedwait(&k->answered, &rt->lock, &ts) == 0)
            ;
        if (k->got) {
            answers++;
            if (k->got_delta < best_delta) {
                best_delta = k->got_delta;
                best_theta = k->got_theta;
            }
        }
        k->waiting_seq = UINT64_MAX;
        pthread_mutex_unlock(&rt->lock);
    }
    if (answers == 0) {
        ives_err_set(err, "the plant answered none of %d clock probes (%s) in %.2f s", RT_CLOCK_TRIES,
                     lab_clock_topic, RT_CLOCK_TRIES * RT_CLOCK_WAIT_NS * 1e-9);
        return lab_blame(err, IVES_S_PLANT);
    }
    /* (an answer the wait gave up on may still come: it is then ignored)
     * An offset within its own error bound is not told from none: the
     * clock is then left as it is, since a correction by a mere estimation
     * error would move this process's periods against the plant's (on one
     * host, or on namespaces, every correction would be that). */
    const int64_t bound = best_delta / 2;
    if (best_theta > bound || best_theta < -bound)
        ives_clock_set_correction_ns(best_theta);
    else
        best_theta = 0;
    pthread_mutex_lock(&rt->lock);
    k->known = true;
    k->offset_ns = -best_theta;
    k->uncertainty_ns = best_delta / 2;
    k->probes = 0;
    k->drift_ns = 0;
    k->last_probe_ns = ives_host_ns();
    pthread_mutex_unlock(&rt->lock);
    return 0;
}

int rt_clock_tick(struct ives_lab *l, struct ives_err *err)
{
    struct lab_rt *rt = l->rt;
    struct rt_clock *k = &rt->clock;
    if (l->self == IVES_S_PLANT)
        return 0;
    int64_t now = ives_host_ns();
    pthread_mutex_lock(&rt->lock);
    bool due = k->known && now - k->last_probe_ns >= RT_CLOCK_PERIOD_NS;
    uint64_t seq = 0;
    if (due) {
        seq = k->seq++;
        k->periodic_seq = seq;
        k->periodic_t1 = now;
        k->last_probe_ns = now;
    }
    pthread_mutex_unlock(&rt->lock);
    return due ? rt_clock_ask(l, seq, now, err) : 0;
}

void ives_lab_rt_clock(struct ives_lab *l, struct ives_lab_clock *out)
{
    struct lab_rt *rt = l->rt;
    memset(out, 0, sizeof *out);
    if (!rt)
        return;
    pthread_mutex_lock(&rt->lock);
    const struct rt_clock *k = &rt->clock;
    out->known = k->known;
    out->reference = l->self == IVES_S_PLANT;
    out->offset_ns = k->offset_ns;
    out->uncertainty_ns = k->uncertainty_ns;
    out->probes = k->probes;
    out->drift_ns = k->drift_ns;
    pthread_mutex_unlock(&rt->lock);
}
