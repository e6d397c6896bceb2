/*
 * ives_service: the shared main() of the lab executables (ives_service.h).
 */
#include "ives_service.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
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

static void service_usage(FILE *out, const struct ives_component *comp, const char *prog)
{
    fprintf(out,
            "usage: %s SCENARIO.ini [--set section.key=value ...] [options]\n"
            "       %s --print-topics\n"
            "  --set         override one scenario key (repeatable), as for ives-sim\n"
            "  --print-topics  print the topics this service publishes and subscribes (its DDS\n"
            "                permissions: deploy/ives-pki) and exit\n"
            "%s%s",
            prog, prog, ives_lab_opts_usage, comp->extra_usage ? comp->extra_usage : "");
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

ives_return_t ives_service_input(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, int64_t t_ns,
                       const void **sample, struct ives_lab_meta *meta, struct ives_err *err)
{
    if (!c->realtime)
        return ives_lab_get(c->lab, t, run, ives_topic_visible_stamp(&c->s, t, t_ns), false, sample, meta, err);
    if (c->in_prologue)
        return ives_lab_rt_first(c->lab, t, run, sample, meta, err);
    return ives_lab_rt_latest(c->lab, t, run, t_ns, sample, meta, NULL, err);
}

/* One run in lockstep: every boundary of the service's grid in simulation time. */
static ives_return_t service_run_lockstep(struct ives_service_ctx *c, const struct ives_component *comp, uint32_t run,
                                struct ives_err *err)
{
    const int64_t end = c->x.n_steps * c->x.h_ns;
    ives_return_t rc = IVES_RC_OK;
    for (int64_t t = 0; rc == 0 && t < end; t += c->period_ns) {
        c->in_prologue = false;
        rc = comp->step(c, run, t, err);
    }
    return rc;
}

/* A step that failed in real time after the machine lost real time (a
 * physics outage of this service's inputs, or more of its periods missed
 * than realtime.max_miss_pct) failed on inputs the run should not have had:
 * a model integrated on blocks held too long can leave its domain (the
 * UEMF's gap closing). Its error says so first, in the words of the
 * verdict, so that the failure reads as the machine's, not the model's. */
static void service_untimely_context(const struct ives_service_ctx *c, const struct ives_pace *pace, int64_t k,
                                     struct ives_err *err)
{
    const uint32_t outages = ives_lab_rt_outages(c->lab);
    const uint64_t missed = pace->misses + pace->skipped;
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
static ives_return_t service_run_realtime(struct ives_service_ctx *c, const struct ives_component *comp, uint32_t run,
                                struct ives_pace *pace, struct ives_err *err)
{
    ives_return_t rc = ives_lab_rt_arm(c->lab, run, &c->t0_ns, err);
    if (rc != 0)
        return rc;
    c->in_prologue = false;
    const int64_t end = c->x.n_steps * c->x.h_ns;
    const int64_t phase = c->self == IVES_S_PLANT ? 0 : (int64_t)c->s.realtime.phase_us * 1000;
    ives_pace_init(pace, c->t0_ns, c->period_ns, phase, (end + c->period_ns - 1) / c->period_ns);
    for (int64_t k; (k = ives_pace_next(pace)) >= 0;) {
        rc = ives_lab_rt_check(c->lab, err);
        if (rc == 0) {
            rc = comp->step(c, run, k * c->period_ns, err);
            if (rc == IVES_RC_ERROR)
                service_untimely_context(c, pace, k, err);
        }
        ives_pace_done(pace, ives_mono_ns());
        if (rc != 0)
            return rc;
    }
    /* the run ends for everybody at the same instant */
    ives_sleep_until_ns(c->t0_ns + end);
    return 0;
}

/* Every run of a periodic service. */
static ives_return_t service_runs(struct ives_service_ctx *c, const struct ives_component *comp, struct ives_err *err)
{
    c->period_ns = ives_service_period_steps(&c->s, c->self) * c->x.h_ns;
    for (uint32_t run = 0; run < (uint32_t)c->n_runs; run++) {
        struct ives_pace pace;
        ives_pace_init(&pace, 0, c->period_ns, 0, 0);
        ives_hist_reset(&c->tau);
        ives_hist_reset(&c->tau_sched);
        ives_return_t rc = IVES_RC_OK;
        if (c->realtime) {
            const struct ives_run_spec *spec = &c->specs[run];
            /* in real time the run's tau is latency on the control link */
            rc = ives_lab_rt_run_begin(c->lab, run, spec->structure == PLANT_ASS_DVAS ? spec->tau_ms : 0.0, err);
        }
        c->in_prologue = true;
        if (rc == 0)
            rc = comp->run_begin ? comp->run_begin(c, run, err) : 0;
        if (rc == 0)
            rc = comp->prologue ? comp->prologue(c, run, err) : IVES_RC_OK;
        if (rc == 0)
            rc = c->realtime ? service_run_realtime(c, comp, run, &pace, err) : service_run_lockstep(c, comp, run, err);
        if (rc == 0 && comp->epilogue)
            rc = comp->epilogue(c, run, err);
        if (rc == 0 && c->realtime)
            rc = ives_lab_rt_run_end(c->lab, run, &pace, c->self == IVES_S_PLANT ? &c->tau : NULL,
                                     c->tau_sched.count ? &c->tau_sched : NULL, err);
        if (c->realtime && pace.misses)
            fprintf(c->log, "%s: run %u: %llu deadline misses (overrun %.3f ms at most, %.3f ms in all), "
                    "%llu periods skipped\n", c->prog, (unsigned)run, (unsigned long long)pace.misses,
                    pace.overrun_max_ns * 1e-6, pace.overrun_total_ns * 1e-6, (unsigned long long)pace.skipped);
        if (comp->run_end)
            comp->run_end(c, run);
        if (rc != 0)
            return rc;
    }
    return 0;
}

/* The lab's options, then the component's own. */
struct service_parse_ctx {
    struct ives_service_ctx *c;
    const struct ives_component *comp;
};

static int service_parse_opt(void *user, int argc, char **argv, int *i, struct ives_err *err)
{
    struct service_parse_ctx *pc = user;
    int taken = ives_lab_parse_opt(&pc->c->opts, argc, argv, i, err);
    if (taken == 0 && pc->comp->parse_opt)
        taken = pc->comp->parse_opt(pc->c, argc, argv, i, err);
    return taken;
}

/* The exit status of a failure (ives_service.h): owed to a peer, or its own. */
static enum ives_component_exit service_failure_status(const struct ives_err *err)
{
    if (err->culprit > 0 && err->culprit <= IVES_NSERVICES)
        return (enum ives_component_exit)(IVES_EXIT_PEER + err->culprit - 1);
    return IVES_EXIT_FAILED;
}

/* After the handshake: the runs, and how they ended. */
static enum ives_component_exit service_life(struct ives_service_ctx *c, const struct ives_component *comp,
                                             struct ives_err *err)
{
    ives_return_t got = ives_lab_handshake(c->lab, err);
    if (got == 0 && c->realtime) {
        got = ives_lab_rt_start(c->lab, &c->s, c->sched, err);
        if (got == 0)
            fprintf(c->log, "%s: real time: %s\n", c->prog, c->sched);
    }
    if (got == 0) {
        fprintf(c->log, "%s: all %d services ready; running\n", c->prog, IVES_NSERVICES);
        got = comp->run ? comp->run(c, err) : service_runs(c, comp, err);
    }
    enum ives_service failed;
    if (got == IVES_RC_STOPPED && ives_lab_stopped_by_process(&failed)) {
        /* not a signal: a sibling of this process failed, and is the cause */
        ives_err_set(err, "stopping: the %s, in this process, failed", ives_service_name(failed));
        err->culprit = 1 + (int)failed;
        got = IVES_RC_ERROR;
    }
    if (got == IVES_RC_STOPPED) {
        fprintf(c->log, "%s: stopped by a signal\n", c->prog);
        ives_lab_close(c->lab, IVES_LAB_END_STOPPED, NULL);
        return IVES_EXIT_STOPPED;
    }
    if (got != 0) {
        /* only 0 is a finished run: any other code that came up this far
         * means the runs were left, and must not read as done */
        if (got > 0)
            ives_err_set(err, "internal error: the runs ended with code %d, not done", got);
        fprintf(c->log, "%s: %s\n", c->prog, err->msg);
        ives_lab_close(c->lab, IVES_LAB_END_FAILED, err);
        return service_failure_status(err);
    }
    ives_lab_close(c->lab, IVES_LAB_END_DONE, NULL);
    /* the CPU of its process: of every component in a container */
    struct rusage ru;
    memset(&ru, 0, sizeof ru);
    (void)getrusage(RUSAGE_SELF, &ru);
    fprintf(c->log, "%s: done; CPU time %.3f s user, %.3f s system\n", c->prog,
            ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6, ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6);
    return IVES_EXIT_DONE;
}

int ives_component_run(const struct ives_component *comp, int argc, char **argv,
                       const struct ives_component_env *env)
{
    struct ives_err err = {{0}, 0};
    char prog[32];
    snprintf(prog, sizeof prog, "ives-%s", ives_service_name(comp->self));
    /* large: off the stack */
    struct ives_service_ctx *c = calloc(1, sizeof *c);
    if (!c) {
        fprintf(env->log, "%s: out of memory\n", prog);
        return IVES_EXIT_FAILED;
    }
    c->self = comp->self;
    c->prog = prog;
    c->log = env->log;
    c->out = env->out;
    ives_lab_opts_default(&c->opts);
    c->opts.log = env->log;
    snprintf(c->sched, sizeof c->sched, "SCHED_OTHER");
    int rc = IVES_EXIT_FAILED;
    if (comp->state_size && !(c->user = calloc(1, comp->state_size))) {
        fprintf(c->log, "%s: out of memory\n", prog);
        goto out_free_ctx;
    }

    struct service_parse_ctx pc = {.c = c, .comp = comp};
    struct ives_args args;
    switch (ives_args_parse(&args, argc, argv, true, service_parse_opt, &pc, &err)) {
    case IVES_ARGS_HELP:
        service_usage(c->out, comp, prog);
        rc = IVES_EXIT_DONE;
        goto out_free_state;
    case IVES_ARGS_BAD:
        fprintf(c->log, "%s: %s\n", prog, err.msg);
        service_usage(c->log, comp, prog);
        rc = IVES_EXIT_USAGE;
        goto out_free_state;
    case IVES_ARGS_OK:
        break;
    }

    uint64_t hash = 0;
    if (ives_args_load_scenario(&args, &c->s, &err) < 0) {
        fprintf(c->log, "%s: %s\n", prog, err.msg);
        goto out_free_state;
    }
    /* the checks ives-sim --print-scenario makes for deploy/ives-lab */
    c->n_runs = ives_scenario_prepare(&c->s, c->specs, &hash, NULL, &err);
    if (c->n_runs < 0) {
        fprintf(c->log, "%s: %s\n", prog, err.msg);
        goto out_free_scenario;
    }
    ives_exchange_init(&c->x, &c->s);
    c->realtime = c->s.run.mode == IVES_MODE_REALTIME;
    if (comp->init && comp->init(c, &err) != IVES_RC_OK) {
        fprintf(c->log, "%s: %s\n", prog, err.msg);
        goto out_finish;
    }
    if (c->realtime)
        ives_lab_rt_schedule(&c->s.realtime, c->sched, sizeof c->sched);
    if (ives_lab_open(&c->lab, comp->self, &c->opts, hash, c->realtime, &err) < 0) {
        fprintf(c->log, "%s: %s\n", prog, err.msg);
        goto out_finish;
    }
    char rate[256];
    service_rate_line(c, rate, sizeof rate);
    ives_lab_log_start(c->lab, c->log, rate);
    /* service_life closes the lab: the participant is deleted once */
    rc = service_life(c, comp, &err);
    c->lab = NULL;

out_finish:
    if (comp->finish)
        comp->finish(c);
out_free_scenario:
    ives_scenario_free(&c->s);
out_free_state:
    free(c->user);
out_free_ctx:
    free(c);
    return rc;
}

int ives_component_main(int argc, char **argv, const struct ives_component *comp)
{
    struct ives_err err = {{0}, 0};
    if (ives_lab_signals_init(&err) < 0) {
        fprintf(stderr, "ives-%s: %s\n", ives_service_name(comp->self), err.msg);
        return IVES_EXIT_FAILED;
    }
    /* alone, without a scenario: deploy/ives-pki asks each service what it
     * needs rather than keeping a copy of the service table */
    if (argc == 2 && strcmp(argv[1], "--print-topics") == 0) {
        ives_lab_print_topics(stdout, comp->self);
        return fflush(stdout) == 0 ? IVES_EXIT_DONE : IVES_EXIT_FAILED;
    }
    const struct ives_component_env env = {.log = stderr, .out = stdout};
    return ives_component_run(comp, argc, argv, &env);
}
