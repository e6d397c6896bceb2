/*
 * loop_analysis: frequency- and eigen-analysis of a state-feedback loop
 *   x' = A x + B_u u + B_w w,  u = K x(t - tau),  z = C x + D u
 * (single input u): closed-loop eigenvalues at tau = 0 (LAPACKE dgeev), the
 * exact delay margin of the loop L(s) = -K (sI - A)^-1 B_u (the smallest tau
 * at which 1 + L(jw) e^{-jw tau} = 0, over every gain crossover |L(jw)| = 1),
 * and the H-infinity norm from w to z at tau = 0 by a frequency sweep.
 * Units: rad/s, Hz, s.
 */
#ifndef LOOP_ANALYSIS_H
#define LOOP_ANALYSIS_H

#include <stdbool.h>

#include "ives_err.h"

#define LOOP_MAX_N 16
#define LOOP_MAX_IO 8

struct loop_system {
    int n;                         /* states */
    int nw, nz;                    /* disturbance inputs, performance outputs */
    double a[LOOP_MAX_N * LOOP_MAX_N];      /* n x n, row-major */
    double bu[LOOP_MAX_N];                   /* n x 1 */
    double bw[LOOP_MAX_N * LOOP_MAX_IO];     /* n x nw */
    double c[LOOP_MAX_IO * LOOP_MAX_N];      /* nz x n */
    double d[LOOP_MAX_IO];                   /* nz x 1 (feedthrough of u) */
    double k[LOOP_MAX_N];                    /* 1 x n gain, u = K x */
};

struct loop_report {
    bool closed_loop_stable;  /* all eigenvalues of A + B_u K in Re < 0 */
    double max_real_eig;      /* 1/s */
    double delay_margin_s;    /* +INF when |L| < 1 at every frequency; 0 when unstable at tau = 0 */
    double crossover_hz;      /* gain crossover that sets the margin (NaN if none) */
    int n_crossovers;
    double hinf_norm;         /* sup over w of sigma_max(G_zw(jw)) at tau = 0 (+INF if unstable) */
    double hinf_peak_hz;
    /* Band diagnostics (docs/controller.md). |L| at f_min: >= 1 means a
     * crossover below f_min is possible and was not searched (normal for a
     * free mode or integral action, where |L| -> inf as w -> 0). The crossover
     * search goes up to search_f_max_hz: f_max_hz, or, when |L(f_max)| > 1,
     * the bound ||A|| + ||K|| ||B_u|| above which |L| < 1 provably. */
    double gain_at_f_min;
    double search_f_max_hz;
};

/* Eigenvalues of A + B_u K: real and imaginary parts (n each). */
int loop_closed_loop_eigs(const struct loop_system *s, double *re, double *im, struct ives_err *err);

/* L(jw) = -K (jwI - A)^-1 B_u. */
int loop_gain(const struct loop_system *s, double w, double *re, double *im, struct ives_err *err);

/* The whole report. f_min_hz..f_max_hz bounds the frequency search (log grid,
 * refined by bisection at each crossover and at the H-inf peak). */
int loop_analyse(const struct loop_system *s, double f_min_hz, double f_max_hz,
                 struct loop_report *r, struct ives_err *err);

/* The same without the H-infinity sweep (hinf_norm NaN, or +INF when unstable):
 * stability and the delay margin, for a design that evaluates many gains. */
int loop_analyse_margin(const struct loop_system *s, double f_min_hz, double f_max_hz,
                        struct loop_report *r, struct ives_err *err);

#endif
