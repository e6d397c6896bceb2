/*
 * ives_signals: the values the models exchange at their period boundaries,
 * and the few formulas that read them.
 *
 * These are the payloads of the lab's DDS topics (idl/ives.idl, converted in
 * common/lab/ives_lab_topics.c); ives-sim passes them in memory with exactly
 * the same content and the same exchange rule (docs/architecture.md):
 *
 *   every model M, at each of its boundaries t_n, reads the latest sample of
 *   each input stamped <= t_n, advances, and publishes a sample stamped
 *   t_n + P_M. No output depends on an input stamped at the same instant, so
 *   there is no algebraic loop.
 *
 * Times are integer nanoseconds of simulation time. Units are SI and given
 * beside each field.
 */
#ifndef IVES_SIGNALS_H
#define IVES_SIGNALS_H

#include <stdint.h>

#include "ives_err.h"

#define IVES_NSTATE22 9     /* eq. 22 state length */
#define IVES_NPHASE 4       /* 8/6 SRM: four phases */
#define IVES_BLOCK_MAX 257  /* samples per block (period/substep + 1) */
#define IVES_ROAD_WINDOW_MAX 8192

/*
 * What the plant did with the control commands of a run, from its start up
 * to the stamp of the state that carries it (cumulative, so that a lost
 * sample loses nothing). The plant clamps every command to
 * controller.u_max_n (docs/model.md, "The actuator limit"); in real time,
 * with no fresh command for realtime.passive_after_periods controller
 * periods (default 3) it applies u = 0, the
 * passive DVAS, until fresh commands return (docs/architecture.md, "Real
 * time": losing the controller).
 */
struct ives_actuation {
    uint64_t applied;          /* control commands applied, each sample counted once */
    uint64_t clamped;          /* of them, beyond +-u_max and clamped to it */
    uint32_t outages;          /* passive outages begun */
    int64_t outage_start_ns;   /* simulation time the last outage began, ns; -1: none */
    int64_t outage_end_ns;     /* simulation time it ended (control resumed), ns; -1: none, or it lasts */
    int64_t passive_ns;        /* simulation time run passive in all, ns */
    uint64_t stale;            /* real time: commands refused as older than their bound, each once */
};

/* Published by the plant at every base step: its state at t_ns. */
struct ives_plant_state {
    int64_t t_ns;
    double x_m;                 /* longitudinal position of the wheel centre, m */
    double v_mps;               /* vehicle speed, m/s */
    double omega_radps;         /* wheel (= SRM rotor) speed, rad/s */
    double z_t_m;               /* tyre ring vertical displacement from static equilibrium, m */
    double zdot_t_mps;          /* its velocity, m/s */
    double ecc_m;               /* ECC = z_stator - z_rotor, m */
    double x22[IVES_NSTATE22];  /* eq. 22 state (DVAS structures; zero for passive), m/s and m */
    struct ives_actuation act;  /* the run's commands up to t_ns */
};

/* One recorded sample of the plant outputs, every run.substep_us; the
 * plant_state topic carries those of the step that ended at its stamp. */
struct ives_plant_record {
    double t_s;
    double sma;        /* sprung mass acceleration, m/s^2 */
    double rs;         /* rattle space z_s - z_ax (passive: z_s - z_ams), m */
    double td;         /* tyre deformation z_ax - z_t (passive: z_mr - z_t), m */
    double ecc;        /* eccentricity z_stator - z_rotor, m */
    double u_n;        /* applied actuator force, N */
    double ftz_n;      /* contact force F_tz, N */
    double fu_n;       /* UEMF on the stator, N */
    double fx_n;       /* longitudinal tyre force, N */
    double torque_nm;  /* motor torque, N*m */
    double omega_radps;
    double v_mps;
    double zr_m;       /* road under the wheel centre, m */
};

/* Published by the road: elevation samples on a uniform grid,
 * z_m[i] at x0_m + i * dx_m. */
struct ives_road_window {
    int64_t t_ns;
    double x0_m;    /* position of the first sample, m */
    double dx_m;    /* sample spacing, m */
    int count;
    double z_m[IVES_ROAD_WINDOW_MAX]; /* elevation, m */
};

/*
 * Published by the SRM: a block of samples, sample j applies at
 * t_ns + j * dt_s (see docs/architecture.md for the one-period lag).
 * Each sample is the average over a window of one dt_s centred on it, so the
 * chopping ripple does not alias into the plant.
 */
struct ives_srm_block {
    int64_t t_ns;
    double dt_s;    /* sample spacing, s */
    int count;      /* samples, <= IVES_BLOCK_MAX */
    /* Per-phase radial-force numerator |T_k| * delta_k of eq. 8 and 9, N*m*rad:
     * the plant evaluates eq. 9 with its own eccentricity. */
    double radial_nm[IVES_BLOCK_MAX][IVES_NPHASE];
    double torque_nm[IVES_BLOCK_MAX];  /* total motor torque on the wheel, N*m */
    double i_ref_a;                    /* speed-loop current reference, A (diagnostic) */
};

/*
 * Published by the tyre: a block of linearised vertical contact forces,
 * predicted along the road for the block's interval. Sample j applies at
 * t_ns + j * dt_s, where the plant evaluates
 *   F_tz = max(0, fz_n[j] + dfz_dz[j] (z_t - z_ref_m[j]) + dfz_dzdot[j] (zdot_t - zdot_ref_mps[j]))
 * and the longitudinal force
 *   F_x = F_tz * (mu_x + dmu_domega (omega - omega_ref) + dmu_dv (v - v_ref)).
 */
struct ives_tire_block {
    int64_t t_ns;
    double dt_s;                          /* sample spacing, s */
    int count;
    double fz_n[IVES_BLOCK_MAX];          /* total contact force F_tz at the reference, N (>= 0) */
    double dfz_dz[IVES_BLOCK_MAX];        /* dF_tz/dz_t, N/m */
    double dfz_dzdot[IVES_BLOCK_MAX];     /* dF_tz/dzdot_t, N*s/m */
    double z_ref_m[IVES_BLOCK_MAX];       /* reference z_t, m */
    double zdot_ref_mps[IVES_BLOCK_MAX];  /* reference zdot_t, m/s */
    double zr_m[IVES_BLOCK_MAX];          /* road elevation under the wheel centre, m (record only) */
    double mu_x;        /* F_x / F_z at the reference slip, - */
    double dmu_domega;  /* d(mu_x)/d(omega), s/rad */
    double dmu_dv;      /* d(mu_x)/d(v), s/m */
    double omega_ref;   /* rad/s */
    double v_ref;       /* m/s */
};

/* Published by the controller: the actuator force, held until the next sample. */
struct ives_control {
    int64_t t_ns;
    double u_n;        /* ASS force, N; +u pushes the body up and the axle down */
    double u_raw_n;    /* K x before saturation, N (diagnostic) */
    double tau_sched_ms; /* a delay-scheduled gain: the extra delay it was interpolated for, ms; -1: fixed */
};

/* Linear interpolation of a road window at x. Fails with a message naming
 * the position and the window when x lies outside it. */
int ives_road_window_elevation(const struct ives_road_window *w, double x_m,
                               double *z_m, struct ives_err *err);

/* Slope dz/dx of the window at x (central difference of the grid), 1. */
int ives_road_window_slope(const struct ives_road_window *w, double x_m,
                           double *slope, struct ives_err *err);

/* Where time t falls in a block of count samples spaced dt_s from t0: the
 * samples j0, j1 around it and the fraction between them, clamped to the end
 * samples (a NaN time gives the first sample). */
void ives_block_locate(int count, double t0_s, double dt_s, double t_s, int *j0, int *j1,
                       double *frac);

/* Samples in the block of a model with the given period: both ends included. */
int ives_block_samples(int period_steps, int exchange_us, int substep_us);

/* Name of eq. 22 state component i ("zdot_s", ..., "z_ax - z_t"), for
 * messages; "?" out of range. */
const char *ives_state22_name(int i);

/*
 * Eq. 9: vertical UEMF on the stator, N, from an SRM block's per-phase
 * numerators radial_nm[k] = |T_k| delta_k (N*m*rad) and the eccentricity
 * eps = z_rotor - z_stator (m), with the nominal air gap l_g (m). It lives
 * here because it is how the plant reads the SRM block's payload.
 * dfu_deps (may be NULL) receives dF_u/d eps, N/m. Fails when the gap closes
 * (|eps cos beta_k| >= 0.95 l_g) or on a non-finite input.
 */
int ives_uemf_vertical(const double radial_nm[IVES_NPHASE], double eps_m, double air_gap_m,
                       double *fu_n, double *dfu_deps, struct ives_err *err);

#endif
