/*
 * ives_transport_dds: the two DDS transports of ives_transport.h, one
 * component per thread, over the lab of ives_lab.h.
 *   lockstep: step(t) for t = 0, P, 2P, ... in simulation time, each input
 *             the sample stamped as the exchange rule says, waited for.
 *   realtime: its thread's scheduling and the receive thread; for each
 *             run the delay injected on the control link, the start
 *             barrier, then step(k P) in the wall-clock slot of period k
 *             (ives_pace), each input the newest one handed over; the run's
 *             statistics to the recorder at its end.
 * Times: simulation ns; CLOCK_MONOTONIC ns for the wall clock.
 */
#include "ives_transport.h"

#include <stdio.h>

#include "ives_clock.h"
#include "ives_service.h"

static ives_return_t dds_lockstep_get(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, int64_t t_ns,
                                      const void **sample, struct ives_lab_meta *meta, struct ives_err *err)
{
    return ives_lab_get(c->lab, t, run, ives_topic_visible_stamp(&c->s, t, t_ns), false, sample, meta, err);
}

static ives_return_t dds_put(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, const void *sample,
                             const struct ives_lab_meta *meta, struct ives_err *err)
{
    return ives_lab_put(c->lab, t, run, sample, meta, err);
}

/* One run in lockstep: every boundary of the component's grid in simulation time. */
static ives_return_t dds_lockstep_steps(struct ives_service_ctx *c, const struct ives_component *comp, uint32_t run,
                                        struct ives_err *err)
{
    const int64_t end = c->x.n_steps * c->x.h_ns;
    ives_return_t rc = IVES_RC_OK;
    for (int64_t t = 0; rc == IVES_RC_OK && t < end; t += c->period_ns) {
        c->in_prologue = false;
        rc = comp->step(c, run, t, err);
    }
    return rc;
}

/* The end of a run: the recorder's copies get what their batches hold. */
static ives_return_t dds_lockstep_run_end(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    (void)run;
    return ives_lab_flush(c->lab, err);
}

const struct ives_transport ives_transport_lockstep = {
    .name = "DDS lockstep",
    .get = dds_lockstep_get,
    .put = dds_put,
    .steps = dds_lockstep_steps,
    .run_end = dds_lockstep_run_end,
};

static void dds_realtime_prepare(struct ives_service_ctx *c)
{
    ives_lab_rt_schedule(&c->s.realtime, c->sched, sizeof c->sched);
}

static ives_return_t dds_realtime_start(struct ives_service_ctx *c, struct ives_err *err)
{
    ives_return_t rc = ives_lab_rt_start(c->lab, &c->s, c->sched, err);
    if (rc == IVES_RC_OK)
        fprintf(c->log, "%s: real time: %s\n", c->prog, c->sched);
    return rc;
}

static ives_return_t dds_realtime_get(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, int64_t t_ns,
                                      const void **sample, struct ives_lab_meta *meta, struct ives_err *err)
{
    if (c->in_prologue)
        return ives_lab_rt_first(c->lab, t, run, sample, meta, err);
    return ives_lab_rt_latest(c->lab, t, run, t_ns, sample, meta, NULL, err);
}

static ives_return_t dds_realtime_peek(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, int64_t t_now_ns,
                                       struct ives_lab_meta *meta, int64_t *stamp_ns, bool *stale,
                                       struct ives_err *err)
{
    return ives_lab_rt_peek(c->lab, t, run, t_now_ns, meta, stamp_ns, stale, err);
}

static ives_return_t dds_realtime_run_begin(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    const struct ives_run_spec *spec = &c->specs[run];
    /* in real time the run's tau is latency on the control link */
    return ives_lab_rt_run_begin(c->lab, run, spec->structure == PLANT_ASS_DVAS ? spec->tau_ms : 0.0, err);
}

/* A step that failed in real time after the machine lost real time (a
 * physics outage of this service's inputs, or more of its periods missed
 * than realtime.max_miss_pct) failed on inputs the run should not have had:
 * a model integrated on blocks held too long can leave its domain (the
 * UEMF's gap closing). Its error says so first, in the words of the
 * verdict, so that the failure reads as the machine's, not the model's. */
static void dds_untimely_context(const struct ives_service_ctx *c, int64_t k, struct ives_err *err)
{
    const uint32_t outages = ives_lab_rt_outages(c->lab);
    const uint64_t missed = c->pace.misses + c->pace.skipped;
    const bool missing = (double)missed * 100.0 > c->s.realtime.max_miss_pct * (double)(k + 1);
    char links[320];
    (void)ives_lab_rt_outage_text(c->lab, links, sizeof links);
    if (outages > 0 || missing)
        ives_err_prefix(err, "the machine could not keep real time (%u physics outage%s of its inputs%s%s; %llu of "
                        "%lld periods missed so far in this run), and then: ", (unsigned)outages,
                        outages == 1 ? "" : "s", links[0] ? ": " : "", links, (unsigned long long)missed,
                        (long long)(k + 1));
}

/* One run in real time: the start barrier, then one boundary per wall-clock
 * period, from the common start. */
static ives_return_t dds_realtime_steps(struct ives_service_ctx *c, const struct ives_component *comp, uint32_t run,
                                        struct ives_err *err)
{
    ives_return_t rc = ives_lab_rt_arm(c->lab, run, &c->t0_ns, err);
    if (rc != IVES_RC_OK)
        return rc;
    c->in_prologue = false;
    const int64_t end = c->x.n_steps * c->x.h_ns;
    const int64_t phase = c->self == IVES_S_PLANT ? 0 : (int64_t)c->s.realtime.phase_us * 1000;
    ives_pace_init(&c->pace, c->t0_ns, c->period_ns, phase, (end + c->period_ns - 1) / c->period_ns);
    for (int64_t k; (k = ives_pace_next(&c->pace)) >= 0;) {
        rc = ives_lab_rt_check(c->lab, err);
        if (rc == IVES_RC_OK) {
            rc = comp->step(c, run, k * c->period_ns, err);
            if (rc == IVES_RC_ERROR)
                dds_untimely_context(c, k, err);
        }
        ives_pace_done(&c->pace, ives_mono_ns());
        if (rc != IVES_RC_OK)
            return rc;
    }
    /* the run ends for everybody at the same instant */
    ives_sleep_until_ns(c->t0_ns + end);
    return IVES_RC_OK;
}

static ives_return_t dds_realtime_run_end(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    /* the copies' last batches before the statistics that close the run */
    if (ives_lab_flush(c->lab, err) != IVES_RC_OK)
        return IVES_RC_ERROR;
    return ives_lab_rt_run_end(c->lab, run, &c->pace, c->self == IVES_S_PLANT ? &c->tau : NULL,
                               c->tau_sched.count ? &c->tau_sched : NULL, err);
}

const struct ives_transport ives_transport_realtime = {
    .name = "DDS real time",
    .get = dds_realtime_get,
    .put = dds_put,
    .peek = dds_realtime_peek,
    .prepare = dds_realtime_prepare,
    .start = dds_realtime_start,
    .run_begin = dds_realtime_run_begin,
    .steps = dds_realtime_steps,
    .run_end = dds_realtime_run_end,
};
