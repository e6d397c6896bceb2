/*
 * plant_model: the quarter-car structures of the paper (eqs. 19, 20, 21) and
 * the wheel's rotation and the vehicle's forward motion (eq. 10), integrated
 * with SUNDIALS: ARKODE's explicit Runge-Kutta (the default) or CVODE's BDF
 * (dense, analytic Jacobian), as plant_params.integrator says.
 *
 * Displacements are measured from static equilibrium, up positive (m); the
 * linear springs carry their static preload, so gravity cancels except in the
 * tyre contact, which enters as (F_tz - static load). Sign conventions
 * (docs/model.md): F_u is the UEMF on the stator, the rotor receives -F_u,
 * F_u from eq. 9 with eps = z_rotor - z_stator; +u pushes the body up and the
 * axle down.
 */
#ifndef PLANT_MODEL_H
#define PLANT_MODEL_H

#include <stdbool.h>
#include <stdint.h>

#include "ives_err.h"
#include "ives_params.h"
#include "ives_signals.h"

#define PLANT_MAX_DOF 5

typedef int (*plant_record_fn)(void *user, const struct ives_plant_record *rec);

struct plant_model;

/* Number of vertical degrees of freedom of a structure (4 or 5). */
int plant_dof(enum plant_structure s);
/* Name of DOF j ("s", "ams", "mr", "ms", "ax", "t"). */
const char *plant_dof_name(enum plant_structure s, int j);
/* Index of the tyre ring DOF. */
int plant_tire_dof(enum plant_structure s);

/*
 * Mass, stiffness and damping matrices (row-major ndof x ndof) of the
 * structure's linear part, built independently of the right-hand side so the
 * tests can check one against the other. The tyre-road contact is not in K.
 */
void plant_linear_matrices(enum plant_structure s, const struct plant_params *p,
                           double *mass, double *stiff, double *damp);

/*
 * The eq. 23 design model of the ASS+DVAS structure in the eq. 22 state:
 * A (9x9), B_w (9x2, w = [F_tz deviation (up), F_u]), B_u (9x1), all row-major,
 * with this project's sign conventions.
 */
void plant_eq23_matrices(const struct plant_params *p, double *a, double *bw, double *bu);

int plant_model_create(struct plant_model **out, enum plant_structure s,
                       const struct plant_params *p, const struct wheel_params *w,
                       bool uemf, double air_gap_m, double static_load_n,
                       double v0_mps, int64_t t0_ns, struct ives_err *err);
void plant_model_free(struct plant_model *m);

/* Overrides the vertical state (tests): z and zdot of every DOF. */
int plant_model_set_vertical(struct plant_model *m, const double *z, const double *zdot,
                             struct ives_err *err);

/*
 * The plant's exchange step: integrates from its current time to t_to_ns with
 * the held inputs (SRM block, tyre block, control), stopping exactly at
 * t_to_ns, and calls record() at every multiple of record_dt_s after the
 * current time up to and including t_to_ns. Any of srm/ctrl may be NULL
 * (no UEMF, no torque / no control).
 */
int plant_step(struct plant_model *m, const struct ives_srm_block *srm,
               const struct ives_tire_block *tire, const struct ives_control *ctrl,
               int64_t t_to_ns, double record_dt_s, plant_record_fn record, void *user,
               struct ives_err *err);

/* In real time the blocks come when they come: with hold, plant_step takes a
 * tyre or SRM block that does not cover the step, holding its first sample
 * before it and its last after it (the tyre's linearisation then still
 * follows z_t through its slopes). Without hold (lockstep, ives-sim), such
 * a block is an error. */
void plant_model_hold_inputs(struct plant_model *m, bool hold);

/* The actuator limit: every control command beyond +-u_max_n (N, > 0) is
 * clamped to it and counted (without a call: no limit). */
void plant_model_limit_control(struct plant_model *m, double u_max_n);

/* The commands of the run so far: applied (each command sample once, by its
 * stamp) and clamped; the outage fields say none (the real-time plant
 * service keeps those). */
void plant_actuation(const struct plant_model *m, struct ives_actuation *out);

/* The plant's current time, ns. */
int64_t plant_output_time(const struct plant_model *m);

/* The state the plant publishes at its current time, with plant_actuation's account. */
void plant_output(const struct plant_model *m, struct ives_plant_state *out);

/* Current vertical state (z then zdot, 2*ndof values). */
void plant_vertical_state(const struct plant_model *m, double *z, double *zdot);

/* The integrator's steps, the right-hand side evaluations and (BDF) the
 * Jacobian evaluations since creation. */
void plant_stats(const struct plant_model *m, long *steps, long *rhs_evals, long *jac_evals);

#endif
