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
    return c->tp->get(c, t, run, t_ns, sample, meta, err);
}

ives_return_t ives_service_output(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, const void *sample,
                                  const struct ives_lab_meta *meta, struct ives_err *err)
{
    return c->tp->put(c, t, run, sample, meta, err);
}

ives_return_t ives_service_peek(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, int64_t t_now_ns,
                                struct ives_lab_meta *meta, int64_t *stamp_ns, bool *stale, struct ives_err *err)
{
    if (!c->tp->peek)
        return IVES_RC_NONE;
    return c->tp->peek(c, t, run, t_now_ns, meta, stamp_ns, stale, err);
}

/* Every run of a periodic service, its boundaries driven by its transport. */
static ives_return_t service_runs(struct ives_service_ctx *c, const struct ives_component *comp, struct ives_err *err)
{
    const struct ives_transport *tp = c->tp;
    c->period_ns = ives_service_period_steps(&c->s, c->self) * c->x.h_ns;
    for (uint32_t run = 0; run < (uint32_t)c->n_runs; run++) {
        ives_pace_init(&c->pace, 0, c->period_ns, 0, 0);
        ives_hist_reset(&c->tau);
        ives_hist_reset(&c->tau_sched);
        ives_return_t rc = tp->run_begin ? tp->run_begin(c, run, err) : IVES_RC_OK;
        c->in_prologue = true;
        if (rc == IVES_RC_OK && comp->run_begin)
            rc = comp->run_begin(c, run, err);
        if (rc == IVES_RC_OK && comp->prologue)
            rc = comp->prologue(c, run, err);
        if (rc == IVES_RC_OK)
            rc = tp->steps(c, comp, run, err);
        if (rc == IVES_RC_OK && comp->epilogue)
            rc = comp->epilogue(c, run, err);
        if (rc == IVES_RC_OK && tp->run_end)
            rc = tp->run_end(c, run, err);
        if (c->pace.misses) /* real time only */
            fprintf(c->log, "%s: run %u: %llu deadline misses (overrun %.3f ms at most, %.3f ms in all), "
                    "%llu periods skipped\n", c->prog, (unsigned)run, (unsigned long long)c->pace.misses,
                    c->pace.overrun_max_ns * 1e-6, c->pace.overrun_total_ns * 1e-6,
                    (unsigned long long)c->pace.skipped);
        if (comp->run_end)
            comp->run_end(c, run);
        if (rc != IVES_RC_OK)
            return rc;
    }
    return IVES_RC_OK;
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
    if (got == IVES_RC_OK && c->tp->start)
        got = c->tp->start(c, err);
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
    c->tp = c->realtime ? &ives_transport_realtime : &ives_transport_lockstep;
    if (comp->init && comp->init(c, &err) != IVES_RC_OK) {
        fprintf(c->log, "%s: %s\n", prog, err.msg);
        goto out_finish;
    }
    if (c->tp->prepare)
        c->tp->prepare(c);
    if (ives_lab_open(&c->lab, comp->self, &c->opts, hash, c->realtime, &err) < 0) {
        fprintf(c->log, "%s: %s\n", prog, err.msg);
        goto out_finish;
    }
    if (ives_lab_copy_batches(c->lab, &c->s, &err) < 0) {
        fprintf(c->log, "%s: %s\n", prog, err.msg);
        ives_lab_close(c->lab, IVES_LAB_END_FAILED, &err);
        c->lab = NULL;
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
