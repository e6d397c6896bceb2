/*
 * ives_inproc: the in-process transport and its one-thread deployment
 * (ives_inproc.h). Each topic has two slots: a component publishing at t_n
 * the sample stamped t_n + P must not overwrite the one stamped t_n, which
 * its readers see until t_n + P. A put replaces the older slot; a get looks
 * for the exact stamp the exchange rule names, so that a step taken out of
 * order is an error, never a wrong sample.
 */
#include "ives_inproc.h"

#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "ives_clock.h"
#include "ives_lab_topics.h"

#define INPROC_SLOTS 2

struct inproc_slot {
    int64_t stamp;   /* INT64_MIN: empty */
    void *mem;       /* the topic's in-memory struct */
};

struct ives_inproc {
    const struct ives_scenario *s;
    struct inproc_slot slot[IVES_NTOPICS][INPROC_SLOTS];
    const struct ives_inproc_sink *sink;
};

/* The bytes of sample that hold its value: the plant state's records and the
 * road window's elevations only as far as they are used (a plant state goes
 * by every base step, and its record array is mostly empty). */
static size_t inproc_used_size(enum ives_topic t, const void *sample)
{
    if (t == IVES_T_PLANT_STATE) {
        const struct ives_plant_msg *m = sample;
        if (m->n_rec < 0 || m->n_rec > IVES_BLOCK_MAX)
            return 0;
        return offsetof(struct ives_plant_msg, rec) + (size_t)m->n_rec * sizeof m->rec[0];
    }
    if (t == IVES_T_ROAD_WINDOW) {
        const struct ives_road_window *w = sample;
        if (w->count < 0 || w->count > IVES_ROAD_WINDOW_MAX)
            return 0;
        return offsetof(struct ives_road_window, z_m) + (size_t)w->count * sizeof w->z_m[0];
    }
    return ives_topic_table[t].mem_size;
}

static ives_return_t inproc_get(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, int64_t t_ns,
                                const void **sample, struct ives_lab_meta *meta, struct ives_err *err)
{
    (void)run;
    const int64_t want = ives_topic_visible_stamp(&c->s, t, t_ns);
    const struct inproc_slot *sl = c->bus->slot[t];
    for (int i = 0; i < INPROC_SLOTS; i++) {
        if (sl[i].stamp != want)
            continue;
        *sample = sl[i].mem;
        if (meta)
            *meta = (struct ives_lab_meta){.wall_ns = 0, .ref_wall_ns = -1, .ref_t_ns = -1, .tau_real_ns = -1,
                                           .act_latency_ns = -1, .arrival_ns = 0, .release_ns = 0};
        return IVES_RC_OK;
    }
    return ives_err_set(err, "in-process: the %s asked for the %s stamped %.6f s (visible at t = %.6f s), which "
                        "is not in its slots: a component stepped out of the exchange's order",
                        ives_service_name(c->self), ives_topic_name(t), want * 1e-9, t_ns * 1e-9);
}

static ives_return_t inproc_put(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, const void *sample,
                                const struct ives_lab_meta *meta, struct ives_err *err)
{
    (void)run;
    (void)meta;
    struct ives_inproc *b = c->bus;
    struct inproc_slot *sl = b->slot[t];
    const int64_t stamp = ives_topic_table[t].mem_t_ns(sample);
    const size_t size = inproc_used_size(t, sample);
    /* what a DDS reader would refuse on arrival (ives_lab_samples.c) */
    if (size == 0)
        return ives_err_set(err, "in-process: the %s published %s stamped %.6f s with more samples than it "
                            "holds", ives_service_name(c->self), ives_topic_name(t), stamp * 1e-9);
    int i = sl[0].stamp <= sl[1].stamp ? 0 : 1;
    if (sl[1 - i].stamp == stamp)
        i = 1 - i; /* the same stamp again: it replaces itself */
    memcpy(sl[i].mem, sample, size);
    sl[i].stamp = stamp;
    if (t == IVES_T_PLANT_STATE && b->sink && b->sink->plant_state)
        return b->sink->plant_state(b->sink->user, sample, err);
    return IVES_RC_OK;
}

const struct ives_transport ives_transport_inproc = {
    .name = "in-process",
    .get = inproc_get,
    .put = inproc_put,
};

static void inproc_bus_free(struct ives_inproc *b)
{
    for (int t = 0; t < IVES_NTOPICS; t++)
        for (int i = 0; i < INPROC_SLOTS; i++)
            free(b->slot[t][i].mem);
}

static ives_return_t inproc_bus_init(struct ives_inproc *b, const struct ives_scenario *s,
                                     const struct ives_inproc_sink *sink, struct ives_err *err)
{
    memset(b, 0, sizeof *b);
    b->s = s;
    b->sink = sink;
    for (int t = 0; t < IVES_NTOPICS; t++)
        for (int i = 0; i < INPROC_SLOTS; i++) {
            b->slot[t][i].stamp = INT64_MIN;
            if (!(b->slot[t][i].mem = calloc(1, ives_topic_table[t].mem_size))) {
                inproc_bus_free(b);
                return ives_err_set(err, "in-process: out of memory");
            }
        }
    return IVES_RC_OK;
}

/* The order the components are stepped in at a boundary: the plant first. */
static int inproc_rank(const struct ives_component *comp)
{
    return comp->self == IVES_S_PLANT ? -1 : (int)comp->self;
}

enum inproc_hook { INPROC_PROLOGUE, INPROC_STEP, INPROC_EPILOGUE };

/* One component's hook of the run at t (one it does not have: nothing to
 * do), timed for the benchmark. */
static ives_return_t inproc_call(const struct ives_component *comp, struct ives_service_ctx *c,
                                 enum inproc_hook hook, int64_t t, struct ives_inproc_stats *stats,
                                 struct ives_err *err)
{
    const double t0 = stats ? ives_clock_s() : 0.0;
    ives_return_t rc = IVES_RC_OK;
    switch (hook) {
    case INPROC_PROLOGUE:
        if (comp->prologue)
            rc = comp->prologue(c, 0, err);
        c->in_prologue = false;
        break;
    case INPROC_STEP:
        rc = comp->step(c, 0, t, err);
        break;
    case INPROC_EPILOGUE:
        if (comp->epilogue)
            rc = comp->epilogue(c, 0, err);
        break;
    }
    if (stats)
        stats->step_wall_s[comp->self] += ives_clock_s() - t0;
    return rc == IVES_RC_OK ? IVES_RC_OK : IVES_RC_ERROR;
}

/* hook, of every component in the stepping order whose boundary t is */
static ives_return_t inproc_call_all(const struct ives_component *const *order, struct ives_service_ctx *const *ctx,
                                     int n, enum inproc_hook hook, int64_t t, struct ives_inproc_stats *stats,
                                     struct ives_err *err)
{
    for (int i = 0; i < n; i++)
        if ((hook != INPROC_STEP || t % ctx[i]->period_ns == 0) &&
            inproc_call(order[i], ctx[i], hook, t, stats, err) != IVES_RC_OK)
            return IVES_RC_ERROR;
    return IVES_RC_OK;
}

/* ives_inproc_run, or with step false ives_inproc_check */
static ives_return_t inproc_deploy(const struct ives_component *const *comps, int n, const struct ives_scenario *s,
                                   const struct ives_run_spec *spec, const struct ives_component_given *given,
                                   const struct ives_inproc_sink *sink, FILE *log, struct ives_inproc_stats *stats,
                                   bool step, struct ives_err *err)
{
    ives_return_t rc = IVES_RC_ERROR;
    const struct ives_component *order[IVES_NSERVICES];
    struct ives_service_ctx *ctx[IVES_NSERVICES] = {NULL};
    char prog[IVES_NSERVICES][32];
    struct ives_inproc bus;
    int made = 0, begun = 0;

    if (n < 1 || n > IVES_NSERVICES)
        return ives_err_set(err, "in-process: %d components", n);
    /* the stepping order: an insertion sort by rank */
    for (int i = 0; i < n; i++) {
        if (comps[i]->self == IVES_S_RECORDER || !comps[i]->step)
            return ives_err_set(err, "in-process: the %s has no period", ives_service_name(comps[i]->self));
        int j = i;
        for (; j > 0 && inproc_rank(order[j - 1]) > inproc_rank(comps[i]); j--)
            order[j] = order[j - 1];
        order[j] = comps[i];
    }
    for (int i = 1; i < n; i++)
        if (order[i]->self == order[i - 1]->self)
            return ives_err_set(err, "in-process: the %s given twice", ives_service_name(order[i]->self));
    if (stats)
        memset(stats, 0, sizeof *stats);
    if (inproc_bus_init(&bus, s, sink, err) != IVES_RC_OK)
        return IVES_RC_ERROR;

    for (; made < n; made++) {
        const struct ives_component *comp = order[made];
        struct ives_service_ctx *c = calloc(1, sizeof *c);
        if (!c || (comp->state_size && !(c->user = calloc(1, comp->state_size)))) {
            free(c);
            ives_err_set(err, "in-process: out of memory");
            goto out_finish;
        }
        ctx[made] = c;
        snprintf(prog[made], sizeof prog[made], "ives-%s", ives_service_name(comp->self));
        c->self = comp->self;
        c->prog = prog[made];
        c->log = log;
        c->out = log;
        c->s = *s; /* a shallow copy: the caller owns what it points to */
        c->specs[0] = *spec;
        c->n_runs = 1;
        /* a check makes what a lab component of this mode would make */
        c->realtime = !step && s->run.mode == IVES_MODE_REALTIME;
        ives_exchange_init(&c->x, s);
        c->period_ns = ives_service_period_steps(s, comp->self) * c->x.h_ns;
        c->tp = &ives_transport_inproc;
        c->bus = &bus;
        c->given = given;
        if (comp->init && comp->init(c, err) != IVES_RC_OK) {
            made++;
            goto out_finish;
        }
    }

    for (; begun < n; begun++) {
        struct ives_service_ctx *c = ctx[begun];
        c->in_prologue = true;
        if (order[begun]->run_begin && order[begun]->run_begin(c, 0, err) != IVES_RC_OK)
            goto out_run_end;
    }
    if (!step) {
        rc = IVES_RC_OK;
        goto out_run_end;
    }
    rc = inproc_call_all(order, ctx, n, INPROC_PROLOGUE, 0, stats, err);
    for (int64_t k = 0; rc == IVES_RC_OK && k < ctx[0]->x.n_steps; k++)
        rc = inproc_call_all(order, ctx, n, INPROC_STEP, k * ctx[0]->x.h_ns, stats, err);
    if (rc == IVES_RC_OK)
        rc = inproc_call_all(order, ctx, n, INPROC_EPILOGUE, 0, stats, err);
    for (int i = 0; rc == IVES_RC_OK && stats && i < n; i++)
        if (order[i]->internal_steps)
            stats->internal_steps[order[i]->self] = order[i]->internal_steps(ctx[i]);

out_run_end:
    /* run_end also for a component whose run_begin failed, as over DDS */
    for (int i = begun < n ? begun : n - 1; i >= 0; i--)
        if (order[i]->run_end)
            order[i]->run_end(ctx[i], 0);
out_finish:
    for (int i = made - 1; i >= 0; i--) {
        if (order[i]->finish)
            order[i]->finish(ctx[i]);
        free(ctx[i]->user);
        free(ctx[i]);
    }
    inproc_bus_free(&bus);
    return rc;
}

ives_return_t ives_inproc_run(const struct ives_component *const *comps, int n, const struct ives_scenario *s,
                              const struct ives_run_spec *spec, const struct ives_component_given *given,
                              const struct ives_inproc_sink *sink, FILE *log, struct ives_inproc_stats *stats,
                              struct ives_err *err)
{
    /* in simulation time whatever run.mode says: ives-synth simulates the
     * designs of a real-time scenario too */
    return inproc_deploy(comps, n, s, spec, given, sink, log, stats, true, err);
}

ives_return_t ives_inproc_check(const struct ives_component *const *comps, int n, const struct ives_scenario *s,
                                const struct ives_run_spec *spec, const struct ives_component_given *given,
                                FILE *log, struct ives_err *err)
{
    return inproc_deploy(comps, n, s, spec, given, NULL, log, NULL, false, err);
}
