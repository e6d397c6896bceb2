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

#endif
