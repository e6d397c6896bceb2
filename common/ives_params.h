/*
 * ives_params: the parameters of every model, as plain data. The scenario
 * (common/scenario/ives_scenario.c) fills them from its key table; each model
 * (services/<x>/<x>_model.c) reads its own. Keeping them here lets the
 * scenario stand on the ground floor without including any model.
 * Units are SI and given beside each field; docs/model.md gives the values.
 */
#ifndef IVES_PARAMS_H
#define IVES_PARAMS_H

#include "ives_signals.h"

/* road (eq. 11) --------------------------------------------------------- */

enum road_profile { ROAD_PROFILE_ISO, ROAD_PROFILE_SINE, ROAD_PROFILE_BUMP, ROAD_PROFILE_CSV };

#define ROAD_PATH_MAX 1024

struct road_params {
    int profile;               /* enum road_profile */
    int iso_class;             /* 0 = A ... 7 = H */
    double n_min_cpm;          /* lowest spatial frequency of the band, cycle/m */
    double n_max_cpm;          /* highest, cycle/m */
    int harmonics;             /* M of eq. 11 */
    int seed;                  /* seed of the random phases phi_k */
    double dx_m;               /* grid spacing of the sampled profile and of the windows, m */
    double sine_amplitude_m;   /* sine: amplitude, m */
    double sine_frequency_hz;  /* sine: temporal frequency at the set speed, Hz */
    double bump_height_m;      /* bump: height, m */
    double bump_length_m;      /* bump: length, m */
    double bump_start_m;       /* bump: position of its start, m */
    char csv_path[ROAD_PATH_MAX]; /* csv: file of "distance_m,elevation_m" rows */
    double window_back_m;      /* window extent behind the wheel, m */
    double window_ahead_m;     /* window extent ahead of the wheel beyond the look-ahead, m */
};

/* srm (eqs. 1-9) -------------------------------------------------------- */

#define SRM_NPOLY 4        /* polynomial coefficients of L_a(i) and L_m(i) */

struct srm_params {
    double la_coef[SRM_NPOLY];  /* L_a(i) = sum a_n i^n, H/A^n (aligned) */
    double lm_coef[SRM_NPOLY];  /* L_m(i) = sum b_n i^n, H/A^n (midway) */
    double lu_h;                /* L_u, unaligned, H */
    double r_phase_ohm;         /* phase resistance, ohm */
    double v_dc_v;              /* DC-link voltage, V */
    double i_max_a;             /* chopping current limit, A */
    double i_band_a;            /* hysteresis band (full width), A */
    double theta_on_deg;        /* turn-on angle, deg (mechanical, from unaligned) */
    double theta_off_deg;       /* turn-off angle, deg */
    double pole_arc_stator_deg; /* stator pole arc, deg */
    double pole_arc_rotor_deg;  /* rotor pole arc, deg */
    double air_gap_m;           /* nominal air gap l_g, m */
    double dt_us;               /* internal integration step, us */
    double speed_kp;            /* speed loop proportional gain, A/(m/s) */
    double speed_ki;            /* speed loop integral gain, A/m */
};

/* tire (eqs. 12-18, magic formula) ------------------------------------ */

enum tire_kind { TIRE_SPRING, TIRE_RRM, TIRE_FCT };

struct tire_params {
    int model;           /* enum tire_kind */
    double q_v1;         /* m*s^2 */
    double q_v2;         /* s */
    double q_fz1;        /* N/m */
    double q_fz2;        /* N/m^2 */
    int n_tr;            /* number of radial elements N_tr */
    double sigma_c_m;    /* half contact length sigma_c, m */
    double k_trd;        /* radial element stiffness, N/m */
    double c_trd;        /* radial element damping, N*s/m */
    double damping_ramp_m; /* deflection over which element damping fades in, m */
    double mf_b;         /* magic formula B, - */
    double mf_c;         /* C, - */
    double mf_d;         /* D as a friction coefficient (peak F_x / F_z), - */
    double mf_e;         /* E, - */
};

/* plant (eqs. 10, 19-21) ------------------------------------------------ */

enum plant_structure { PLANT_PASSIVE, PLANT_DVAS, PLANT_ASS_DVAS };

struct plant_params {
    double m_s;    /* quarter sprung mass, kg */
    double m_ams;  /* passive: stator + axle (eq. 19), kg */
    double m_mr;   /* rotor, kg */
    double m_ms;   /* DVAS: stator, kg */
    double m_ax;   /* DVAS: axle, kg */
    double m_t;    /* tyre ring, kg */
    double k_s;    /* suspension stiffness, N/m */
    double c_s;    /* suspension damping, N*s/m */
    double k_b;    /* motor bearing stiffness, N/m */
    double k_d;    /* DVAS stiffness, N/m */
    double c_d;    /* DVAS damping, N*s/m */
    double k_t;    /* tyre sidewall stiffness, N/m */
    double c_t;    /* tyre damping, N*s/m */
    int integrator; /* enum plant_integrator */
    double rtol;   /* the integrator's relative tolerance, - */
    double atol_m; /* its absolute tolerance on displacements, m (velocities: x100 /s) */
};

/* The plant's integrator (docs/model.md, "The plant's integrator"). */
enum plant_integrator { PLANT_INTEGRATOR_ERK, PLANT_INTEGRATOR_BDF };

struct wheel_params {
    double r_t;          /* effective rolling radius R_t, m */
    double mu_rr;        /* rolling resistance coefficient mu, - */
    double i_t;          /* wheel rotational inertia I_t, kg*m^2 */
    double m_quarter;    /* quarter vehicle mass (sum m) for the forward motion, kg */
    double cda_m2;       /* drag area per quarter car (C_d A / 4), m^2 */
    double rho_air;      /* air density, kg/m^3 */
};

/* controller (eq. 29): a gains file, read by common/scenario/ives_gains.c -- */

#define CONTROLLER_NAME_MAX 128
#define CONTROLLER_HASH_MAX 32
#define CONTROLLER_SCHEDULE_MAX 8 /* designs of a delay-scheduled controller (= CFG_KEYED_MAX) */

struct controller_gains {
    char name[CONTROLLER_NAME_MAX];   /* "name" of the gains file */
    double k[IVES_NSTATE22];          /* "K", N/(m/s) on the velocities, N/m on the deflections */
    double gamma;                     /* "gamma" (NaN when the file has none) */
    double tau_max_ms;                /* "tau_max_ms" (NaN when absent) */
    char plant_hash[CONTROLLER_HASH_MAX]; /* "plant_hash" of the design model ("" when absent) */
    double eta;                       /* "eta" of the delay-dependent design (NaN when absent) */
    double rho;                       /* "rho" of eqs. 32/34 (NaN when absent) */
    int solver_status;                /* "solver"."status" (-1 when absent) */
    double solver_rel_gap;            /* "solver"."rel_gap" (NaN when absent) */
    /* A delay-scheduled controller (controller.schedule = measured): its
     * designs, K at each extra delay, interpolated linearly in the delay
     * (controller_model.h); n_schedule = 0 for a fixed K. */
    int n_schedule;
    double schedule_tau_ms[CONTROLLER_SCHEDULE_MAX];          /* ascending, ms */
    double schedule_k[CONTROLLER_SCHEDULE_MAX][IVES_NSTATE22];
};

#endif
