/*
 * srm_model: the 8/6 four-phase switched reluctance in-wheel motor
 * (paper eqs. 1-9) and its drive (current chopping, speed loop).
 *
 * Inductance, eq. 1-2: L(theta, i) = L0(i) - L1(i) cos(Nr theta) + L2(i) cos(2 Nr theta)
 * with L_a(i), L_m(i) polynomials and L_u constant; theta = 0 unaligned,
 * theta = 30 deg aligned (per phase, mechanical). Flux linkage eq. 3, voltage
 * eq. 4-5, torque from co-energy eq. 6-7, radial force eq. 8 with delta the
 * pole overlap angle, vertical UEMF eq. 9. Units: H, A, V, Wb, N*m, rad, m, N.
 */
#ifndef SRM_MODEL_H
#define SRM_MODEL_H

#include <stdint.h>

#include "ives_err.h"
#include "ives_params.h"
#include "ives_signals.h"

#define SRM_NR 6           /* rotor poles */
#define SRM_NS 8           /* stator poles */

struct srm_model;


/* Checks every field (finite, in range, L(theta, i) > 0 on a grid of
 * theta in [0, 60 deg] and i in [0, 2 i_max]); messages name srm.<field>. */
int srm_params_validate(const struct srm_params *p, struct ives_err *err);

/* Phase structure angles beta_k of eq. 9, rad: 0, 45, 90, 135 deg. */
double srm_beta(int phase);

/* Per-phase rotor position (0 = unaligned, pi/6 = aligned), rad, in [0, pi/3). */
double srm_phase_angle(double theta_mech_rad, int phase);

double srm_inductance(const struct srm_params *p, double theta_rad, double i_a);     /* eq. 1, H */
double srm_flux(const struct srm_params *p, double theta_rad, double i_a);           /* eq. 3, Wb */
double srm_dflux_dtheta(const struct srm_params *p, double theta_rad, double i_a);   /* Wb/rad */
double srm_phase_torque(const struct srm_params *p, double theta_rad, double i_a);   /* eq. 7, N*m */
double srm_overlap(const struct srm_params *p, double theta_rad);                    /* delta, rad */
/* Eq. 8: F_rk = -|T_k| delta / l_g, N (attractive, negative). */
double srm_radial_force(const struct srm_params *p, double theta_rad, double i_a);


/* Drive: rotor angle, four phase currents, chopper states, speed loop. */
int srm_model_create(struct srm_model **out, const struct srm_params *p,
                     double v_set_mps, int64_t t0_ns, struct ives_err *err);
void srm_model_free(struct srm_model *m);

/*
 * Advances the drive from t_from_ns to t_to_ns at constant wheel speed omega
 * and vehicle speed v (the held inputs), and fills out->radial_nm/torque_nm
 * with count = (t_to - t_from)/dt + 1 samples at t_from + j dt_sample_s, each
 * the average over [t_j - dt/2, t_j + dt/2]. out->t_ns is set to t_to_ns.
 * The first call must start at t0; later calls must continue at the previous
 * t_to with the same dt (sample 0 then repeats the previous last sample).
 * omega >= 0 (forward rotation); the speed loop updates i_ref once per call
 * from the held v. Fails if a phase current exceeds 2 i_max.
 */
int srm_step(struct srm_model *m, double omega_radps, double v_mps,
             int64_t t_from_ns, int64_t t_to_ns, double dt_sample_s,
             struct ives_srm_block *out, struct ives_err *err);

/* Largest phase current reached since creation, A (for the chopping test). */
double srm_peak_current(const struct srm_model *m);
/* Phase current k now, A. */
double srm_phase_current(const struct srm_model *m, int phase);

/*
 * Fig. 3a,b: runs the drive alone at constant omega with the current
 * reference fixed at i_max (no speed loop) for `revolutions` after one
 * revolution of settling, and returns the mean and standard deviation of the
 * total torque for the given turn-on/off angles.
 */
int srm_torque_stats(const struct srm_params *p, double omega_radps,
                     double theta_on_deg, double theta_off_deg, int revolutions,
                     double *t_mean_nm, double *t_std_nm, struct ives_err *err);

#endif
