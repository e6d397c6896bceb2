/*
 * synth_model: H-infinity state-feedback synthesis for the ASS+DVAS quarter
 * car from the paper's LMIs, solved with CSDP through lmi_sdp.
 *  - delay-free: eqs. 33-34 (bounded-real lemma in X = P^-1, W = K X);
 *  - delay-dependent: eqs. 31-32, made convex by the congruence with
 *    diag(X, X, I, X, I, X), Q~ = X Q X, R~ = X R X, W = K X, and a fixed
 *    scalar eta (docs/controller.md derives it).
 * The design model is eq. 23 with the project's sign conventions, built from
 * the same scenario parameters the plant integrates, so the two cannot drift.
 * Units: the eq. 22 state (m/s, m), u in N, gamma in the units of z1/w.
 */
#ifndef SYNTH_MODEL_H
#define SYNTH_MODEL_H

#include <stdint.h>

#include "ives_err.h"
#include "ives_scenario.h"
#include "lmi_sdp.h"
#include "loop_analysis.h"

#define SYNTH_N 9      /* eq. 22 state */
#define SYNTH_NR 8     /* eq. 23 without its rigid-body mode (see synth_design) */
#define SYNTH_NP 10    /* plant linearisation: eq. 22 state plus z_t */
#define SYNTH_NW 2     /* w = [F_tz deviation, F_u] */
#define SYNTH_NZ1 2    /* z1 = [SMA, ECC] */
#define SYNTH_NZ2 3    /* z2 = [RS / z1_max, TD / z2_max, u / u_max] */

/*
 * Eq. 27's matrices, row-major, and their minimal form. Eq. 23 has no
 * tyre-road stiffness, so a common vertical velocity of all five masses is an
 * eigenvector of A with eigenvalue 0. The actuator is an internal force
 * (B_u has no net momentum), and z1 and z2 do not see the mode, so it is
 * uncontrollable and unobservable: no gain moves it, and the strict LMIs
 * (A + B_u K Hurwitz) are infeasible with it. The synthesis works on the
 * 8 relative coordinates x_r = S x (velocities relative to the axle, and the
 * four deflections), A_r = S A S+, B_r = S B, C_r = C S+ (exact, since S A
 * and C vanish on the mode), and K = K_r S.
 */
struct synth_design {
    double a[SYNTH_N * SYNTH_N];
    double bw[SYNTH_N * SYNTH_NW];
    double bu[SYNTH_N];
    double c1[SYNTH_NZ1 * SYNTH_N];
    double d1[SYNTH_NZ1];
    double c2[SYNTH_NZ2 * SYNTH_N];
    double d2[SYNTH_NZ2];
    double s[SYNTH_NR * SYNTH_N];      /* x_r = S x */
    double s_pinv[SYNTH_N * SYNTH_NR]; /* a right inverse: S S+ = I */
    double ar[SYNTH_NR * SYNTH_NR];
    double bwr[SYNTH_NR * SYNTH_NW];
    double bur[SYNTH_NR];
    double c1r[SYNTH_NZ1 * SYNTH_NR];
    double c2r[SYNTH_NZ2 * SYNTH_NR];
    /*
     * The synthesis model: eq. 23 with the tyre's contact linearised at
     * static equilibrium (stiffness k_contact, damping c_contact, from the
     * tyre model at the set speed), state x_c = [x (eq. 22), z_t - z_r] and
     * disturbance w_c = [z_r', F_u]: the road velocity replaces the contact
     * force, which the feedback itself changes.
     */
    double k_contact, c_contact;       /* N/m, N*s/m */
    double ac[SYNTH_NP * SYNTH_NP];
    double bwc[SYNTH_NP * SYNTH_NW];
    double buc[SYNTH_NP];
    double c1c[SYNTH_NZ1 * SYNTH_NP];
    double c2c[SYNTH_NZ2 * SYNTH_NP];
};

struct synth_gains {
    double k[SYNTH_N];
    double gamma;
    double eta;              /* NaN for the delay-free design */
    double rho;
    double tau_max_s;        /* 0 for the delay-free design */
    struct lmi_result solver;
    double lmi_max_eig;      /* largest eigenvalue of any of its LMIs at the solution (< 0: satisfied) */
};

/* Eq. 23 and eq. 27 from the scenario (plant.*, controller.u_max_n, z limits),
 * their minimal form, and the synthesis model with the linearised contact. */
int synth_design_model(const struct ives_scenario *s, struct synth_design *d, struct ives_err *err);

/* The loop as the design model sees it: eq. 23's minimal form, with the
 * gain K_r = K S+ (a gain's component along the rigid mode is not seen). */
void synth_design_loop(const struct synth_design *d, const double k[SYNTH_N], struct loop_system *ls);

/* The simulated plant linearised at the scenario's operating point (the
 * synthesis model: contact from the tyre model, w = [z_r', F_u]). */
void synth_plant_loop(const struct synth_design *d, const double k[SYNTH_N], struct loop_system *ls);

/* A design counts as feasible when CSDP reports success (0) or reduced
 * accuracy (3) and every LMI, re-assembled from the returned variables,
 * has its largest eigenvalue below 0 (lmi_max_eig). */
int synth_feasible(const struct synth_gains *g);

/* One point of a search, for the caller's report. */
typedef void (*synth_trial_fn)(void *user, const struct synth_gains *g);

/* The least gamma over the log grids of rho (and eta for the delay-dependent
 * design) of the scenario's [synth] section; returns 1 if a feasible point
 * was found, 0 if none, -1 on error. */
int synth_search_delay_free(const struct synth_design *d, const struct ives_synth_params *p,
                            struct synth_gains *best, synth_trial_fn trial, void *user, struct ives_err *err);
int synth_search_delay_dependent(const struct synth_design *d, const struct ives_synth_params *p,
                                 double tau_max_s, struct synth_gains *best, synth_trial_fn trial,
                                 void *user, struct ives_err *err);

#endif
