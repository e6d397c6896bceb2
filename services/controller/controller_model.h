/*
 * controller_model: the ASS state feedback u = sat(K x(t - tau), u_max)
 * (paper eq. 29), with x the eq. 22 state and a pure delay tau.
 *
 * Sign convention (docs/model.md): +u pushes the sprung mass up
 * and the axle down, i.e. B_u = [+1/m_s 0 0 -1/m_ax 0 0 0 0 0]^T. The paper's
 * printed eq. 21 has -u on m_s; its published gains only damp the body with +u.
 * Units: K in N/(m/s) for the five velocities and N/m for the four
 * deflections; u in N; tau in s.
 */
#ifndef CONTROLLER_MODEL_H
#define CONTROLLER_MODEL_H

#include <stdbool.h>
#include <stdint.h>

#include "ives_err.h"
#include "ives_params.h"
#include "ives_signals.h"

#define CONTROLLER_DELAY_MAX_STEPS 1000000            /* 1000 s at 1 ms: bounds the allocation */

/* A pure delay line of `delay_steps` samples of IVES_NSTATE22 values:
 * push(x_n) returns x_{n - delay_steps}, zeros (equilibrium) before the start;
 * delay_steps = 0 returns x_n itself. 0 <= delay_steps <= CONTROLLER_DELAY_MAX_STEPS.
 * The returned array belongs to the line and is valid until the next push. */
struct controller_delay;
int controller_delay_create(struct controller_delay **out, int delay_steps, struct ives_err *err);
void controller_delay_free(struct controller_delay *d);
const double *controller_delay_push(struct controller_delay *d, const double x[IVES_NSTATE22]);

/* Saturation to [-u_max, u_max]. */
double controller_saturate(double u, double u_max);

struct controller_model;

/* tau_s must be a whole multiple of period_s (error otherwise). */
int controller_model_create(struct controller_model **out, const struct controller_gains *g,
                            double tau_s, double period_s, double u_max_n,
                            struct ives_err *err);
void controller_model_free(struct controller_model *c);

/* The controller's exchange step: takes the plant state stamped t_n, returns the
 * output stamped t_n + period, u = sat(K x(t_n - tau)).
 * It must be called once per controller period: consecutive input stamps must
 * differ by exactly one period (the delay is counted in calls), and t_out_ns
 * must be later than in->t_ns (exchange rule: no output from an input stamped
 * at the same instant). A non-finite x22 entry or a broken stamp is an error;
 * the controller state and *out are then left unchanged. */
int controller_step(struct controller_model *c, const struct ives_plant_state *in,
                    int64_t t_out_ns, struct ives_control *out, struct ives_err *err);

/* The feedback alone, u = sat(K x) of the state given, stamped t_out_ns,
 * with no delay line and no rule on the input stamps: the lab's real-time
 * mode, where the delay is the real one of the loop. A non-finite x22 entry
 * is an error; *out is then left unchanged. */
int controller_feedback(const struct controller_model *c, const struct ives_plant_state *in,
                        int64_t t_out_ns, struct ives_control *out, struct ives_err *err);

/* tau / period, the delay in controller calls. */
int controller_model_delay_steps(const struct controller_model *c);

/*
 * Delay scheduling (controller.schedule = measured; docs/controller.md,
 * "Delay-scheduled control"). A scheduled controller's gains hold designs
 * K_i for extra delays tau_i (ascending); its gain at an extra delay tau is
 * the linear interpolation between the two designs around tau, and the end
 * designs' gains outside [tau_1, tau_n]. controller_model_create() sets it
 * for its tau_s (lockstep: the scenario's tau drives the schedule).
 */
void controller_schedule_gain(const struct controller_gains *g, double tau_ms, double k[IVES_NSTATE22]);

/* Whether the model's gains are a schedule. */
bool controller_model_scheduled(const struct controller_model *c);

/* A scheduled model's gain for extra delay tau_ms (a fixed one: no change).
 * The outputs carry tau_sched_ms = tau_ms; a fixed gain's carry -1. */
void controller_model_schedule(struct controller_model *c, double tau_ms);

/*
 * The online estimate that drives the schedule in real time. Each
 * controller period gives one sample of the loop delay, in ms: the sensing
 * latency (the state's age when the controller uses it) plus the actuation
 * latency the plant reports back (ives::PlantState.act_latency_ns). The
 * scheduled extra delay is the running 95th percentile of the last
 * CONTROLLER_ESTIMATE_WINDOW samples minus the loop's own delay (one
 * controller period: what tau = 0 means in a design, docs/model.md,
 * "Timing"), floored at 0, with hysteresis:
 *   - until CONTROLLER_ESTIMATE_MIN samples have come, it holds the start
 *     value (the largest design delay: the conservative gain);
 *   - then it locks on to the estimate once;
 *   - after that it rises at once to an estimate above it, and falls only
 *     when the estimate is more than CONTROLLER_ESTIMATE_HYST_MS below it,
 *     and then by at most CONTROLLER_ESTIMATE_FALL_MS_PER_S.
 * A rise makes the gain more conservative, so it is never delayed; a fall
 * makes it more aggressive, so it is slow and needs a clear margin.
 */
#define CONTROLLER_ESTIMATE_WINDOW 256
#define CONTROLLER_ESTIMATE_MIN 32
#define CONTROLLER_ESTIMATE_HYST_MS 2.0
#define CONTROLLER_ESTIMATE_FALL_MS_PER_S 10.0

struct controller_delay_estimate {
    double sample_ms[CONTROLLER_ESTIMATE_WINDOW];
    int n, head;               /* samples held, next slot */
    double own_ms;             /* the loop's own delay, one controller period, ms */
    double tau_ms;             /* the scheduled extra delay, ms */
    bool locked;
};

void controller_estimate_init(struct controller_delay_estimate *e, double period_s, double start_ms);
/* Takes one loop-delay sample (ms; a non-finite or negative one is not
 * taken), dt_s after the previous; returns the scheduled extra delay, ms. */
double controller_estimate_push(struct controller_delay_estimate *e, double loop_ms, double dt_s);
/* The running 95th percentile of the samples held (NaN when none), ms. */
double controller_estimate_p95(const struct controller_delay_estimate *e);

#endif
