/*
 * tire_model: the frequency-compatible tyre (paper eqs. 12-18) and the
 * magic-formula longitudinal force.
 *
 * The tyre ring (mass m_t of the plant, displacement z_t from static
 * equilibrium) meets the road through two parallel parts:
 *  - the rigid-ring residual contact, eq. 12-14: rho = rho0 + z_r - z_t + q_V1 omega^2,
 *    F_tzc = q_Fzr3 rho^3 + q_Fzr2 rho^2 + q_Fzr1 rho for rho > 0, else 0;
 *  - the flexible-ring radial elements over the contact patch, eq. 15-17.
 * F_tz = F_tzc + F_tzp (eq. 18), never negative: the tyre can leave the road.
 * rho0 is the static ring deflection, solved at creation so that
 * F_tz = static load on a flat road at the initial wheel speed.
 * Magic formula: F_x = F_z D sin(C atan(B k - E (B k - atan(B k)))), k = slip.
 * Units: m, rad/s, N, N/m.
 */
#ifndef TIRE_MODEL_H
#define TIRE_MODEL_H

#include <stdint.h>

#include "ives_err.h"
#include "ives_params.h"
#include "ives_signals.h"


struct tire_model;


/* The contact state the force depends on. */
struct tire_contact_input {
    double x_m;           /* wheel-centre longitudinal position, m */
    double z_t_m;         /* ring displacement from static equilibrium, m */
    double zdot_t_mps;    /* m/s */
    double v_mps;         /* forward speed, m/s (the road moves under the patch at v) */
    double omega_radps;   /* wheel speed, rad/s */
};

/* Eq. 14 coefficients at wheel speed omega, with the sidewall stiffness k_t.
 * q[0] = q_Fzr1 (N/m), q[1] = q_Fzr2 (N/m^2), q[2] = q_Fzr3 (N/m^3).
 * q[0] and q[2] are as printed; q[1] is the dimensionally consistent
 * k_t (k_t q_Fz2 + q_Fzr1 q_Fz2) s / (k_t - q_Fz1 s)^2, s = 1 + q_V2 |omega|
 * (docs/model.md). Meaningful only while k_t > q_Fz1 s. */
void tire_rrm_coefficients(const struct tire_params *p, double k_t, double omega_radps,
                           double q[3]);

/*
 * k_t: sidewall stiffness (plant), r_t: rolling radius, static_load_n: weight
 * carried by the tyre, omega0: initial wheel speed. Solves rho0.
 */
int tire_model_create(struct tire_model **out, const struct tire_params *p,
                      double k_t, double r_t, double static_load_n, double omega0_radps,
                      struct ives_err *err);
void tire_model_free(struct tire_model *m);

double tire_static_deflection(const struct tire_model *m);  /* rho0, m */
double tire_static_load(const struct tire_model *m);        /* N */

/*
 * F_tz for the given state on the given road window, N, and its partial
 * derivatives with respect to z_t (N/m) and zdot_t (N*s/m). Either derivative
 * pointer may be NULL. zr_m (may be NULL) receives the road under the centre.
 */
int tire_vertical_force(const struct tire_model *m, const struct tire_contact_input *in,
                        const struct ives_road_window *road,
                        double *fz_n, double *dfz_dz, double *dfz_dzdot, double *zr_m,
                        struct ives_err *err);

/*
 * The same evaluation split into the residual contact (RRM, eq. 13) and the
 * radial elements (FRM, eq. 15-17), for diagnostics and the documentation.
 * For TIRE_SPRING the linear spring is reported as the RRM part.
 */
struct tire_force_parts {
    double fzc_n;        /* F_tzc, N */
    double fzp_n;        /* F_tzp, N */
    double dfzc_dz;      /* dF_tzc/dz_t, N/m */
    double dfzp_dz;      /* dF_tzp/dz_t, N/m */
    double dfzp_dzdot;   /* dF_tzp/dzdot_t, N*s/m (the RRM has no damping) */
    double rho_m;        /* residual deflection of eq. 12, m */
    double zr_m;         /* road under the wheel centre, m */
    int elements_in_contact; /* radial elements with gamma > 0 */
};
int tire_vertical_force_parts(const struct tire_model *m, const struct tire_contact_input *in,
                              const struct ives_road_window *road,
                              struct tire_force_parts *out, struct ives_err *err);

/* Longitudinal slip k = (omega r - v) / max(|v|, 0.1 m/s). */
double tire_slip(const struct tire_model *m, double omega_radps, double v_mps);

/* Magic formula F_x / F_z at slip k, and d/dk. */
double tire_mf_mu(const struct tire_params *p, double slip, double *dmu_dslip);

/*
 * The tyre's exchange step: from the plant state `ref` (stamped ref->t_ns),
 * predicts the contact along x(t) = ref->x + ref->v (t - t_ref) and
 * z_t(t) = ref->z_t + ref->zdot_t (t - t_ref) for samples at
 * t_start_ns + j dt_s, j = 0..count-1, and fills the linearised block.
 * out->t_ns = t_start_ns.
 */
int tire_compute_block(const struct tire_model *m, const struct ives_plant_state *ref,
                       const struct ives_road_window *road, int64_t t_start_ns,
                       double dt_s, int count, struct ives_tire_block *out,
                       struct ives_err *err);

#endif
