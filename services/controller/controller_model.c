/*
 * controller_model: the ASS delayed state feedback of paper eq. 29,
 *   u(t_n + P) = sat(K x(t_n - tau), u_max),
 * with x the eq. 22 state (5 velocities in m/s, 4 deflections in m), K in
 * N/(m/s) and N/m, u in N, tau and the controller period P in s. The gains
 * come from a JSON file read by common/scenario/ives_gains.c (the paper's K_t
 * and K_c of Section 4.1 are presets in deploy/gains/). Sign convention and
 * delays: docs/model.md.
 */
#include "controller_model.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------- delay line */

/* delay_steps + 1 slots: the newest sample is written first, then the slot
 * delay_steps behind it is read, so delay_steps = 0 returns the new sample. */
struct controller_delay {
    int delay_steps;
    int head;        /* slot the next push writes */
    double *slots;   /* (delay_steps + 1) x IVES_NSTATE22, zero-initialised */
};

int controller_delay_create(struct controller_delay **out, int delay_steps, struct ives_err *err)
{
    if (!out)
        return ives_err_set(err, "controller_delay_create: NULL output pointer");
    *out = NULL;
    if (delay_steps < 0 || delay_steps > CONTROLLER_DELAY_MAX_STEPS)
        return ives_err_set(err, "delay line: delay_steps = %d, must be in 0..%d",
                            delay_steps, CONTROLLER_DELAY_MAX_STEPS);
    struct controller_delay *d = calloc(1, sizeof *d);
    if (!d)
        return ives_err_set(err, "delay line: out of memory");
    d->delay_steps = delay_steps;
    d->head = 0;
    /* calloc's zeros are the plant's equilibrium: x = 0 for t < 0. */
    d->slots = calloc((size_t)delay_steps + 1, sizeof(double) * IVES_NSTATE22);
    if (!d->slots) {
        ives_err_set(err, "delay line: out of memory for %d samples", delay_steps + 1);
        goto out_free_line;
    }
    *out = d;
    return 0;
out_free_line:
    free(d);
    return -1;
}

void controller_delay_free(struct controller_delay *d)
{
    if (!d)
        return;
    free(d->slots);
    free(d);
}

/* The sample the next push of x will return, without changing the line. */
static const double *controller_delay_peek(const struct controller_delay *d, const double x[IVES_NSTATE22])
{
    if (d->delay_steps == 0)
        return x;
    int oldest = d->head + 1 == d->delay_steps + 1 ? 0 : d->head + 1;
    return d->slots + (size_t)oldest * IVES_NSTATE22;
}

const double *controller_delay_push(struct controller_delay *d, const double x[IVES_NSTATE22])
{
    int nslots = d->delay_steps + 1;
    memcpy(d->slots + (size_t)d->head * IVES_NSTATE22, x, sizeof(double) * IVES_NSTATE22);
    int oldest = d->head + 1 == nslots ? 0 : d->head + 1;
    const double *delayed = d->slots + (size_t)(d->delay_steps == 0 ? d->head : oldest)
                                           * IVES_NSTATE22;
    d->head = oldest;
    return delayed;
}

/* ------------------------------------------------------------- controller */

double controller_saturate(double u, double u_max)
{
    if (u > u_max)
        return u_max;
    if (u < -u_max)
        return -u_max;
    return u;
}

struct controller_model {
    double k[IVES_NSTATE22];
    struct controller_gains sched;   /* a scheduled controller's designs (n_schedule > 0) */
    double tau_sched_ms;             /* the delay its gain is set for; -1: fixed gain */
    double u_max_n;
    double period_s;
    int64_t period_ns;
    int delay_steps;
    struct controller_delay *delay;
    int have_previous_input;
    int64_t previous_input_ns;
};

int controller_model_create(struct controller_model **out, const struct controller_gains *g,
                            double tau_s, double period_s, double u_max_n,
                            struct ives_err *err)
{
    if (!out || !g)
        return ives_err_set(err, "controller_model_create: NULL output or gains");
    *out = NULL;
    for (int i = 0; i < IVES_NSTATE22; i++) {
        if (!ives_finite(g->k[i]))
            return ives_err_set(err, "controller: gains '%s': K[%d] (gain on %s) is not finite",
                                g->name, i, ives_state22_name(i));
    }
    if (g->n_schedule < 0 || g->n_schedule > CONTROLLER_SCHEDULE_MAX)
        return ives_err_set(err, "controller: gains '%s': %d designs in its schedule (0 to %d)", g->name,
                            g->n_schedule, CONTROLLER_SCHEDULE_MAX);
    for (int j = 0; j < g->n_schedule; j++) {
        if (!ives_finite(g->schedule_tau_ms[j]) || (j > 0 && !(g->schedule_tau_ms[j] > g->schedule_tau_ms[j - 1])))
            return ives_err_set(err, "controller: gains '%s': schedule delay %d (%g ms) is not finite and "
                                "ascending", g->name, j, g->schedule_tau_ms[j]);
        for (int i = 0; i < IVES_NSTATE22; i++)
            if (!ives_finite(g->schedule_k[j][i]))
                return ives_err_set(err, "controller: gains '%s': design %d of its schedule: K[%d] is not finite",
                                    g->name, j, i);
    }
    if (!ives_finite(period_s) || !(period_s > 0.0))
        return ives_err_set(err, "controller: period (controller.period_steps x run.exchange_us) = %g ms, "
                            "must be finite and > 0",
                            period_s * 1e3);
    double period_ns_real = period_s * 1e9;
    if (period_ns_real > 1e15 || period_ns_real < 0.5)
        return ives_err_set(err, "controller: period (controller.period_steps x run.exchange_us) = %g ms "
                            "is outside 1 ns .. 1e6 s",
                            period_s * 1e3);
    int64_t period_ns = (int64_t)llround(period_ns_real);
    if (fabs(period_ns_real - (double)period_ns) > 1e-6 * period_ns_real)
        return ives_err_set(err, "controller: period = %.12g ms is not a whole number of "
                            "nanoseconds", period_s * 1e3);
    if (!ives_finite(tau_s) || !(tau_s >= 0.0))
        return ives_err_set(err, "controller.tau_ms = %g, must be finite and >= 0", tau_s * 1e3);
    if (!ives_finite(u_max_n) || !(u_max_n > 0.0))
        return ives_err_set(err, "controller.u_max_n = %g, must be finite and > 0", u_max_n);

    double ratio = tau_s / period_s;
    if (ratio > (double)CONTROLLER_DELAY_MAX_STEPS + 0.5)
        return ives_err_set(err, "controller.tau_ms = %g is more than %d controller periods "
                            "of %g ms", tau_s * 1e3, CONTROLLER_DELAY_MAX_STEPS, period_s * 1e3);
    double steps = round(ratio);
    /* The delay is realised in whole controller calls, so a fractional tau
     * would silently become a different delay. */
    if (fabs(tau_s - steps * period_s) > 1e-9 * fmax(tau_s, period_s))
        return ives_err_set(err, "controller.tau_ms = %g is not a whole multiple of the "
                            "controller period %g ms", tau_s * 1e3, period_s * 1e3);

    struct controller_model *c = calloc(1, sizeof *c);
    if (!c)
        return ives_err_set(err, "controller: out of memory");
    memcpy(c->k, g->k, sizeof c->k);
    c->tau_sched_ms = -1.0;
    if (g->n_schedule > 0) {
        c->sched = *g;
        controller_model_schedule(c, tau_s * 1e3);
    }
    c->u_max_n = u_max_n;
    c->period_s = period_s;
    c->period_ns = period_ns;
    c->delay_steps = (int)steps;
    if (controller_delay_create(&c->delay, c->delay_steps, err) != 0) {
        ives_err_prefix(err, "controller.tau_ms = %g: ", tau_s * 1e3);
        goto out_free_model;
    }
    *out = c;
    return 0;
out_free_model:
    free(c);
    return -1;
}

void controller_model_free(struct controller_model *c)
{
    if (!c)
        return;
    controller_delay_free(c->delay);
    free(c);
}

int controller_model_delay_steps(const struct controller_model *c)
{
    return c->delay_steps;
}

/* u = sat(K x) of x, into out; fails on a non-finite state or product. */
static int controller_law(const struct controller_model *c, const double x[IVES_NSTATE22], int64_t x_ns,
                          int64_t t_out_ns, struct ives_control *out, struct ives_err *err)
{
    double u_raw = 0.0;
    for (int i = 0; i < IVES_NSTATE22; i++)
        u_raw += c->k[i] * x[i];
    if (!ives_finite(u_raw))
        return ives_err_set(err, "controller: K x overflowed (%g) for the state of %lld ns", u_raw,
                            (long long)x_ns);
    out->t_ns = t_out_ns;
    out->u_raw_n = u_raw;
    out->u_n = controller_saturate(u_raw, c->u_max_n);
    out->tau_sched_ms = c->tau_sched_ms;
    return 0;
}

static int controller_check_state(const struct ives_plant_state *in, struct ives_err *err)
{
    for (int i = 0; i < IVES_NSTATE22; i++) {
        if (!ives_finite(in->x22[i]))
            return ives_err_set(err, "controller: plant state x22[%d] (%s) stamped %lld ns "
                                "is not finite (%g)", i, ives_state22_name(i),
                                (long long)in->t_ns, in->x22[i]);
    }
    return 0;
}

int controller_feedback(const struct controller_model *c, const struct ives_plant_state *in,
                        int64_t t_out_ns, struct ives_control *out, struct ives_err *err)
{
    if (!c || !in || !out)
        return ives_err_set(err, "controller_feedback: NULL argument");
    if (controller_check_state(in, err) < 0)
        return -1;
    return controller_law(c, in->x22, in->t_ns, t_out_ns, out, err);
}

int controller_step(struct controller_model *c, const struct ives_plant_state *in,
                    int64_t t_out_ns, struct ives_control *out, struct ives_err *err)
{
    if (!c || !in || !out)
        return ives_err_set(err, "controller_step: NULL argument");
    if (controller_check_state(in, err) < 0)
        return -1;
    if (t_out_ns <= in->t_ns)
        return ives_err_set(err, "controller: output stamp %lld ns is not later than the "
                            "input stamp %lld ns (exchange rule: output at t_n + P)",
                            (long long)t_out_ns, (long long)in->t_ns);
    if (c->have_previous_input) {
        int64_t prev = c->previous_input_ns;
        if (prev > INT64_MAX - c->period_ns || in->t_ns != prev + c->period_ns)
            return ives_err_set(err, "controller: input stamped %lld ns after one stamped "
                                "%lld ns; expected exactly one controller period (%lld ns) "
                                "later, because the delay tau is counted in calls",
                                (long long)in->t_ns, (long long)prev,
                                (long long)c->period_ns);
    }
    /* Evaluated before the push so that a failure leaves the line untouched. */
    const double *x = controller_delay_peek(c->delay, in->x22);
    if (controller_law(c, x, in->t_ns - (int64_t)c->delay_steps * c->period_ns, t_out_ns, out, err) < 0)
        return -1;
    controller_delay_push(c->delay, in->x22);
    c->have_previous_input = 1;
    c->previous_input_ns = in->t_ns;
    return 0;
}

/* ------------------------------------------------------- delay scheduling */

void controller_schedule_gain(const struct controller_gains *g, double tau_ms, double k[IVES_NSTATE22])
{
    int n = g->n_schedule;
    if (n <= 0) {
        memcpy(k, g->k, sizeof g->k);
        return;
    }
    if (!(tau_ms > g->schedule_tau_ms[0])) {
        memcpy(k, g->schedule_k[0], sizeof g->schedule_k[0]);
        return;
    }
    if (tau_ms >= g->schedule_tau_ms[n - 1]) {
        memcpy(k, g->schedule_k[n - 1], sizeof g->schedule_k[0]);
        return;
    }
    int j = 0;
    while (tau_ms >= g->schedule_tau_ms[j + 1])
        j++;
    double w = (tau_ms - g->schedule_tau_ms[j]) / (g->schedule_tau_ms[j + 1] - g->schedule_tau_ms[j]);
    for (int i = 0; i < IVES_NSTATE22; i++)
        k[i] = (1.0 - w) * g->schedule_k[j][i] + w * g->schedule_k[j + 1][i];
}

bool controller_model_scheduled(const struct controller_model *c)
{
    return c->sched.n_schedule > 0;
}

void controller_model_schedule(struct controller_model *c, double tau_ms)
{
    if (c->sched.n_schedule <= 0 || !ives_finite(tau_ms))
        return;
    controller_schedule_gain(&c->sched, tau_ms, c->k);
    c->tau_sched_ms = tau_ms;
}

void controller_estimate_init(struct controller_delay_estimate *e, double period_s, double start_ms)
{
    memset(e, 0, sizeof *e);
    e->own_ms = period_s * 1e3;
    e->tau_ms = start_ms;
}

/* The k-th smallest of v[0..n) (0-based), by quickselect: the estimate runs
 * every controller period, so no full sort. v is reordered. */
static double estimate_select(double *v, int n, int k)
{
    int lo = 0, hi = n - 1;
    while (lo < hi) {
        double pivot = v[lo + (hi - lo) / 2];
        int i = lo, j = hi;
        while (i <= j) {
            while (v[i] < pivot)
                i++;
            while (v[j] > pivot)
                j--;
            if (i <= j) {
                double t = v[i];
                v[i++] = v[j];
                v[j--] = t;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            break;
    }
    return v[k];
}

double controller_estimate_p95(const struct controller_delay_estimate *e)
{
    if (e->n == 0)
        return NAN;
    double v[CONTROLLER_ESTIMATE_WINDOW];
    memcpy(v, e->sample_ms, sizeof(double) * (size_t)e->n);
    /* the nearest-rank 95th percentile: the ceil(0.95 n)-th of n */
    int r = (int)ceil(0.95 * e->n) - 1;
    return estimate_select(v, e->n, r < 0 ? 0 : r);
}

double controller_estimate_push(struct controller_delay_estimate *e, double loop_ms, double dt_s)
{
    if (ives_finite(loop_ms) && loop_ms >= 0.0) {
        e->sample_ms[e->head] = loop_ms;
        e->head = (e->head + 1) % CONTROLLER_ESTIMATE_WINDOW;
        if (e->n < CONTROLLER_ESTIMATE_WINDOW)
            e->n++;
    }
    if (e->n < CONTROLLER_ESTIMATE_MIN)
        return e->tau_ms;
    double target = fmax(0.0, controller_estimate_p95(e) - e->own_ms);
    if (!e->locked) {
        e->locked = true;
        e->tau_ms = target;
    } else if (target > e->tau_ms) {
        e->tau_ms = target;
    } else if (target < e->tau_ms - CONTROLLER_ESTIMATE_HYST_MS) {
        double dt = ives_finite(dt_s) && dt_s > 0.0 ? dt_s : 0.0;
        e->tau_ms = fmax(target, e->tau_ms - CONTROLLER_ESTIMATE_FALL_MS_PER_S * dt);
    }
    return e->tau_ms;
}
