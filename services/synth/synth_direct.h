/*
 * synth_direct: the direct design of the state feedback u = K x(t - tau)
 * with the exact delay (ives-synth --method direct; docs/controller.md,
 * "Direct design"). No bounding lemma: the objective and the constraints
 * are evaluated on the plant linearised as --check linearises it (eq. 23
 * with the tyre contact, the synthesis model of synth_model.h), with the
 * loop's delay in the frequency response,
 *   u(s) = D(s) K x(s),  D(s) = e^{-s (tau_d + P)} (1 - e^{-s P}) / (s P),
 * the design delay tau_d, and the exchange's one controller period P with its
 * zero-order hold. The road is the scenario's ISO 8608 spectrum at the set
 * speed, as a road velocity of flat PSD 4 pi^2 G_d(n0) n0^2 v over the band
 * [n_min v, n_max v] of the road model. RMS values come from integrating
 * |H(j 2 pi f)|^2 times that PSD over the band.
 *   objective:   the RMS SMA, or its ISO 2631-1 W_k-weighted RMS;
 *   constraints: the exact delay margin of the loop (loop_analysis.h) is at
 *                least the loop's own delay 1.5 P + tau_d + margin_extra, so
 *                that tau_d + margin_extra is left beyond what the sampled
 *                loop has at tau = 0; 3 u_rms <= u_max;
 *                3 RS_rms <= z1_max; TD_rms <= td_factor TD_rms of K = 0
 *                (the passive DVAS).
 * Units: s, Hz, m/s^2, m, N; K in N/(m/s) and N/m.
 */
#ifndef SYNTH_DIRECT_H
#define SYNTH_DIRECT_H

#include <stdbool.h>

#include "ives_err.h"
#include "ives_scenario.h"
#include "road_model.h"
#include "synth_model.h"

enum synth_objective { SYNTH_OBJ_SMA, SYNTH_OBJ_SMA_WK };

#define SYNTH_DIRECT_NF 600 /* frequencies of the road band in a design's RMS integrals */

struct synth_direct_params {
    double tau_d_s;          /* the delay designed for */
    double period_s;         /* the controller period P of the exchange */
    int objective;           /* enum synth_objective */
    double f_lo_hz, f_hi_hz; /* the road band at the set speed */
    double road_vel_psd;     /* the road velocity's one-sided PSD, (m/s)^2/Hz */
    int n_freq;              /* log-spaced frequencies of the RMS integrals (SYNTH_DIRECT_NF) */
    double own_delay_s;      /* the loop's own delay: P, and P / 2 of the hold (docs/model.md, "Timing") */
    double margin_extra_s;   /* the margin required beyond tau_d and the loop's own delay, 10 ms */
    double u_max_n, z1_max_m, z2_max_m;
    double td_factor;        /* 1.2 */
    double td_passive_m;     /* TD_rms of K = 0 (filled by synth_direct_params_init) */
};

/* What one gain gives on the linear model. */
struct synth_direct_eval {
    double sma, sma_wk;      /* RMS, m/s^2 */
    double u, rs, td;        /* RMS, N and m */
    double margin_s;         /* exact delay margin, s (+inf: none; 0: unstable at tau = 0) */
    bool stable;             /* closed loop at tau = 0 */
    double objective;        /* the one minimised */
    double worst;            /* the largest constraint value (<= 0: all met), normalised */
};

/* The parameters from the scenario, for tau_d and an objective; computes
 * the passive DVAS's TD_rms. */
int synth_direct_params_init(struct synth_direct_params *p, const struct synth_design *d,
                             const struct ives_scenario *s, double tau_d_s, int objective, struct ives_err *err);

/* The linear model's figures for gain k. */
int synth_direct_evaluate(const struct synth_design *d, const struct synth_direct_params *p, const double k[SYNTH_N],
                          struct synth_direct_eval *e, struct ives_err *err);

/* The constraints' values for an evaluation: [margin, u, RS, TD], each <= 0
 * when met, in relative terms. */
void synth_direct_constraints(const struct synth_direct_params *p, const struct synth_direct_eval *e,
                              double c[4]);

/* The design on the linear model: COBYLA (NLopt) from each start (n_starts
 * gains), keeping the best feasible result; 1 when one was found, 0 when
 * none is feasible (best then holds the least infeasible), -1 on error.
 * evals counts the evaluations. */
int synth_direct_linear(const struct synth_design *d, const struct synth_direct_params *p,
                        const double (*starts)[SYNTH_N], int n_starts, double best[SYNTH_N],
                        struct synth_direct_eval *best_eval, int *evals, struct ives_err *err);

/* Figures on the nonlinear simulation (ives_sim's sim_run), over a set of
 * road seeds: RMS values are means over the seeds, peaks and the saturated
 * share their largest. */
struct synth_direct_sim {
    double sma, sma_wk, ecc, rs, td;  /* mean RMS over the RMS window, m/s^2, m */
    double peak_rs, peak_u;           /* largest |RS| (m) and |u| (N) over the runs */
    double saturated;                 /* largest share of a run's records at u_max */
};

#define SYNTH_DIRECT_MAX_SEEDS 8

/* The simulations of a design: the scenario's runs, cut at run.rms_end_s,
 * on each of n_seeds road seeds (road models built once). */
struct synth_direct_bench {
    struct ives_scenario s;           /* the scenario, run.duration_s = run.rms_end_s */
    int seeds[SYNTH_DIRECT_MAX_SEEDS];
    int n_seeds;
    struct road_model *roads[SYNTH_DIRECT_MAX_SEEDS];
    int threads;
};

int synth_direct_bench_init(struct synth_direct_bench *b, const struct ives_scenario *s, const int *seeds,
                            int n_seeds, int threads, struct ives_err *err);
void synth_direct_bench_free(struct synth_direct_bench *b);

/* Case 2's passive DVAS (k NULL) or the ASS+DVAS with gain k at extra delay
 * tau_ms (a whole number of controller periods), on every seed. */
int synth_direct_simulate(const struct synth_direct_bench *b, const double *k, double tau_ms,
                          struct synth_direct_sim *out, struct ives_err *err);

/* The simulated constraints of a design, each <= 0 when met: no saturation
 * (peak |u| below 0.999 u_max and no record at the limit), peak |RS| <=
 * z1_max, mean TD_rms <= td_factor times dvas's; whether all are met. */
bool synth_direct_sim_constraints(const struct synth_direct_params *p, const struct synth_direct_sim *x,
                                  const struct synth_direct_sim *dvas, double c[3]);

/* The refinement on the simulation: COBYLA (NLopt) from k_lin over at most
 * max_evals evaluations of the bench at tau_d (0: k_lin alone), minimising
 * the mean objective (SMA or its W_k RMS) subject to the linear model's
 * delay margin (as in synth_direct_linear) and synth_direct_sim_constraints.
 * k_out is the best feasible point seen (k_lin itself if none), sim_out its
 * figures, start_sim k_lin's; 1 when k_out is feasible, 0 when not, -1 on
 * error. */
int synth_direct_refine(const struct synth_design *d, const struct synth_direct_params *p,
                        const struct synth_direct_bench *b, const struct synth_direct_sim *dvas,
                        const double k_lin[SYNTH_N], int max_evals, double k_out[SYNTH_N],
                        struct synth_direct_sim *sim_out, struct synth_direct_sim *start_sim, int *evals,
                        struct ives_err *err);

#endif
