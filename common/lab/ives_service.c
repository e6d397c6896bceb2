/*
 * ives_service: the shared main() of the lab executables (ives_service.h).
 */
#include "ives_service.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/resource.h>

#include "ives_args.h"
#include "ives_clock.h"
#include "ives_pace.h"
#include "ives_prepare.h"

int64_t ives_topic_period_ns(const struct ives_scenario *s, enum ives_topic t)
{
    return ives_service_period_steps(s, ives_topic_publisher(t)) * ives_exchange_ns(s);
}

int64_t ives_topic_visible_stamp(const struct ives_scenario *s, enum ives_topic t, int64_t t_ns)
{
    int64_t p = ives_topic_period_ns(s, t);
    return t_ns / p * p;
}

int64_t ives_topic_last_stamp(const struct ives_service_ctx *c, enum ives_topic t)
{
    if (t == IVES_T_PLANT_STATE)
        return c->x.n_steps * c->x.h_ns;
    /* boundaries k < n_steps on the publisher's grid, each stamped k h + P */
    int64_t p = ives_topic_period_ns(&c->s, t);
    int64_t last_boundary = (c->x.n_steps - 1) * c->x.h_ns / p * p;
    return last_boundary + p;
}

bool ives_topic_in_run(const struct ives_service_ctx *c, enum ives_topic t, int r)
{
    return t != IVES_T_CONTROL || c->specs[r].structure == PLANT_ASS_DVAS;
}

static void service_usage(FILE *out, const struct ives_service_ops *ops, const char *prog)
{
    fprintf(out,
            "usage: %s SCENARIO.ini [--set section.key=value ...] [options]\n"
            "       %s --print-topics\n"
            "  --set         override one scenario key (repeatable), as for ives-sim\n"
            "  --print-topics  print the topics this service publishes and subscribes (its DDS\n"
            "                permissions: deploy/ives-pki) and exit\n"
            "%s%s",
            prog, prog, ives_lab_opts_usage, ops->extra_usage ? ops->extra_usage : "");
}

static void service_rate_line(const struct ives_service_ctx *c, char *buf, size_t len)
{
    const char *mode = c->realtime ? "realtime" : "lockstep";
    int steps = ives_service_period_steps(&c->s, c->self);
    if (steps == 0)
        snprintf(buf, len, "event-driven (records what arrives), %d runs of %g s, mode %s",
                 c->n_runs, c->s.run.duration_s, mode);
    else if (c->self == IVES_S_PLANT)
        snprintf(buf, len, "every %g ms (the base step, run.exchange_us = %d us), %d runs of %g s, mode %s",
                 c->x.h_ns * 1e-6, c->s.run.exchange_us, c->n_runs, c->s.run.duration_s, mode);
    else
        snprintf(buf, len, "every %g ms (%s = %d base steps of %g ms), %d runs of %g s, mode %s",
                 steps * c->x.h_ns * 1e-6, ives_service_period_key(c->self), steps, c->x.h_ns * 1e-6,
                 c->n_runs, c->s.run.duration_s, mode);
    if (c->realtime && steps > 0) {
        size_t n = strlen(buf);
        snprintf(buf + n, len - n, " (wall clock, %g ms into each period)",
                 c->self == IVES_S_PLANT ? 0.0 : c->s.realtime.phase_us * 1e-3);
    }
}

int ives_service_input(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, int64_t t_ns,
                       const void **sample, struct ives_lab_meta *meta, struct ives_err *err)
{
    if (!c->realtime)
        return ives_lab_get(c->lab, t, run, ives_topic_visible_stamp(&c->s, t, t_ns), false, sample, meta, err);
    if (c->in_prologue)
        return ives_lab_rt_first(c->lab, t, run, sample, meta, err);
    return ives_lab_rt_latest(c->lab, t, run, t_ns, sample, meta, NULL, err);
}

/* One run in lockstep: every boundary of the service's grid in simulation time. */
static int service_run_lockstep(struct ives_service_ctx *c, const struct ives_service_ops *ops, uint32_t run,
                                struct ives_err *err)
{
    const int64_t end = c->x.n_steps * c->x.h_ns;
    int rc = 0;
    for (int64_t t = 0; rc == 0 && t < end; t += c->period_ns) {
        c->in_prologue = false;
        rc = ops->boundary(c, run, t, err);
    }
    return rc;
}

/* One run in real time: the start barrier, then one boundary per wall-clock
 * period, from the common start. */
static int service_run_realtime(struct ives_service_ctx *c, const struct ives_service_ops *ops, uint32_t run,
                                struct ives_pace *pace, struct ives_err *err)
{
    int rc = ives_lab_rt_arm(c->lab, run, &c->t0_ns, err);
    if (rc != 0)
        return rc;
    c->in_prologue = false;
    const int64_t end = c->x.n_steps * c->x.h_ns;
    const int64_t phase = c->self == IVES_S_PLANT ? 0 : (int64_t)c->s.realtime.phase_us * 1000;
    ives_pace_init(pace, c->t0_ns, c->period_ns, phase, (end + c->period_ns - 1) / c->period_ns);
    for (int64_t k; (k = ives_pace_next(pace)) >= 0;) {
        rc = ives_lab_rt_check(c->lab, err);
        if (rc == 0)
            rc = ops->boundary(c, run, k * c->period_ns, err);
        ives_pace_done(pace, ives_mono_ns());
        if (rc != 0)
            return rc;
    }
    /* the run ends for everybody at the same instant */
    ives_sleep_until_ns(c->t0_ns + end);
    return 0;
}

/* Every run of a periodic service. */
static int service_runs(struct ives_service_ctx *c, const struct ives_service_ops *ops, struct ives_err *err)
{
    c->period_ns = ives_service_period_steps(&c->s, c->self) * c->x.h_ns;
    for (uint32_t run = 0; run < (uint32_t)c->n_runs; run++) {
        struct ives_pace pace;
        ives_pace_init(&pace, 0, c->period_ns, 0, 0);
        ives_hist_reset(&c->tau);
        ives_hist_reset(&c->tau_sched);
        int rc = 0;
        if (c->realtime) {
            const struct ives_run_spec *spec = &c->specs[run];
            /* in real time the run's tau is latency on the control link */
            rc = ives_lab_rt_run_begin(c->lab, run, spec->structure == PLANT_ASS_DVAS ? spec->tau_ms : 0.0, err);
        }
        c->in_prologue = true;
        if (rc == 0)
            rc = ops->run_begin ? ops->run_begin(c, run, err) : 0;
        if (rc == 0)
            rc = ops->prologue(c, run, err);
        if (rc == 0)
            rc = c->realtime ? service_run_realtime(c, ops, run, &pace, err) : service_run_lockstep(c, ops, run, err);
        if (rc == 0 && ops->epilogue)
            rc = ops->epilogue(c, run, err);
        if (rc == 0 && c->realtime)
            rc = ives_lab_rt_run_end(c->lab, run, &pace, c->self == IVES_S_PLANT ? &c->tau : NULL,
                                     c->tau_sched.count ? &c->tau_sched : NULL, err);
        if (c->realtime && pace.misses)
            fprintf(stderr, "%s: run %u: %llu deadline misses (overrun %.3f ms at most, %.3f ms in all), "
                    "%llu periods skipped\n", c->prog, (unsigned)run, (unsigned long long)pace.misses,
                    pace.overrun_max_ns * 1e-6, pace.overrun_total_ns * 1e-6, (unsigned long long)pace.skipped);
        if (ops->run_end)
            ops->run_end(c, run);
        if (rc != 0)
            return rc;
    }
    return 0;
}

/* The lab's options, then the service's own. */
struct service_parse_ctx {
    struct ives_service_ctx *c;
    const struct ives_service_ops *ops;
};

static int service_parse_opt(void *user, int argc, char **argv, int *i, struct ives_err *err)
{
    struct service_parse_ctx *pc = user;
    int taken = ives_lab_parse_opt(&pc->c->opts, argc, argv, i, err);
    if (taken == 0 && pc->ops->parse_opt)
        taken = pc->ops->parse_opt(pc->c, argc, argv, i, err);
    return taken;
}

int ives_service_main(int argc, char **argv, const struct ives_service_ops *ops)
{
    static struct ives_service_ctx ctx; /* large: keep it off the stack */
    struct ives_service_ctx *c = &ctx;
    struct ives_err err = {{0}};
    char prog[32];
    snprintf(prog, sizeof prog, "ives-%s", ives_service_name(ops->self));
    memset(c, 0, sizeof *c);
    c->self = ops->self;
    c->prog = prog;
    ives_lab_opts_default(&c->opts);

    if (ives_lab_signals_init(&err) < 0) {
        fprintf(stderr, "%s: %s\n", prog, err.msg);
        return 1;
    }
    /* alone, without a scenario: deploy/ives-pki asks each service what it
     * needs rather than keeping a copy of the service table */
    if (argc == 2 && strcmp(argv[1], "--print-topics") == 0) {
        ives_lab_print_topics(stdout, ops->self);
        return fflush(stdout) == 0 ? 0 : 1;
    }
    struct service_parse_ctx pc = {.c = c, .ops = ops};
    struct ives_args args;
    switch (ives_args_parse(&args, argc, argv, true, service_parse_opt, &pc, &err)) {
    case IVES_ARGS_HELP:
        service_usage(stdout, ops, prog);
        return 0;
    case IVES_ARGS_BAD:
        fprintf(stderr, "%s: %s\n", prog, err.msg);
        service_usage(stderr, ops, prog);
        return 2;
    case IVES_ARGS_OK:
        break;
    }

    int rc = 1;
    uint64_t hash = 0;
    if (ives_args_load_scenario(&args, &c->s, &err) < 0) {
        fprintf(stderr, "%s: %s\n", prog, err.msg);
        return 1;
    }
    /* the checks ives-sim --print-scenario makes for deploy/ives-lab */
    c->n_runs = ives_scenario_prepare(&c->s, c->specs, &hash, NULL, &err);
    if (c->n_runs < 0) {
        fprintf(stderr, "%s: %s\n", prog, err.msg);
        goto out_free_scenario;
    }
    ives_exchange_init(&c->x, &c->s);
    c->realtime = c->s.run.mode == IVES_MODE_REALTIME;
    if (ops->prepare && ops->prepare(c, &err) < 0) {
        fprintf(stderr, "%s: %s\n", prog, err.msg);
        goto out_cleanup;
    }
    if (c->realtime)
        ives_lab_rt_schedule(&c->s.realtime);
    if (ives_lab_open(&c->lab, ops->self, &c->opts, hash, c->realtime, &err) < 0) {
        fprintf(stderr, "%s: %s\n", prog, err.msg);
        goto out_cleanup;
    }
    char rate[256];
    service_rate_line(c, rate, sizeof rate);
    ives_lab_log_start(c->lab, stderr, rate);

    int got = ives_lab_handshake(c->lab, &err);
    if (got == 0 && c->realtime) {
        got = ives_lab_rt_start(c->lab, &c->s, &err);
        if (got == 0)
            fprintf(stderr, "%s: real time: %s\n", prog, ives_lab_rt_sched(c->lab));
    }
    if (got == 0) {
        fprintf(stderr, "%s: all %d processes ready; running\n", prog, IVES_NSERVICES);
        got = ops->run ? ops->run(c, &err) : service_runs(c, ops, &err);
    }
    if (got == IVES_LAB_STOPPED) {
        fprintf(stderr, "%s: stopped by a signal\n", prog);
        ives_lab_close(c->lab, IVES_LAB_END_STOPPED, NULL);
        rc = 0;
    } else if (got != 0) {
        /* only 0 is a finished run: any other code that came up this far
         * means the runs were left, and must not read as done */
        if (got > 0)
            ives_err_set(&err, "internal error: the runs ended with code %d, not done", got);
        fprintf(stderr, "%s: %s\n", prog, err.msg);
        ives_lab_close(c->lab, IVES_LAB_END_FAILED, err.msg);
    } else {
        ives_lab_close(c->lab, IVES_LAB_END_DONE, NULL);
        /* the launcher takes this line as the proof of a complete run */
        struct rusage ru;
        memset(&ru, 0, sizeof ru);
        (void)getrusage(RUSAGE_SELF, &ru);
        fprintf(stderr, "%s: done; CPU time %.3f s user, %.3f s system\n", prog,
                ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6,
                ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6);
        rc = 0;
    }
    c->lab = NULL;

out_cleanup:
    if (ops->cleanup)
        ops->cleanup(c);
out_free_scenario:
    ives_scenario_free(&c->s);
    return rc;
}
