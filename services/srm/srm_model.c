/*
 * srm_model: the 8/6 four-phase exterior-rotor switched reluctance in-wheel
 * motor of paper section 2.1 (eqs. 1-9) and its drive (soft current
 * chopping, speed loop). docs/model.md gives every interpretation.
 *
 *   eq. 1-2  L(theta, i) = L0(i) - L1(i) cos(Nr theta) + L2(i) cos(2 Nr theta),
 *            the incremental inductance dpsi/di, H
 *   eq. 3    psi = Lam0(i) - cos(Nr theta) Lam1(i) + cos(2 Nr theta) Lam2(i),
 *            Lam_j = int_0^i L_j di, Wb
 *   eq. 4-5  di/dt = (U - R i - omega dpsi/dtheta) / L, A/s
 *   eq. 6-7  T = dW'/dtheta = Nr sin(Nr theta) M1(i) - 2 Nr sin(2 Nr theta) M2(i),
 *            M_j = int_0^i Lam_j di, N*m
 *   eq. 8    F_rk = -|T_k| delta_k / l_g, N
 *   eq. 9    F_u = sum_k [-N_k/(l_g - eps cos b_k) + N_k/(l_g + eps cos b_k)] cos b_k,
 *            N_k = |T_k| delta_k, eps = z_rotor - z_stator, N (on the stator)
 *
 * Angles are mechanical, rad, per phase theta = 0 unaligned, pi/6 aligned.
 */
#include "srm_model.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#define SRM_DEG (M_PI / 180.0)
#define SRM_PITCH_RAD (M_PI / 3.0)   /* rotor pole pitch, 60 deg: one electrical period */
#define SRM_ALIGNED_RAD (M_PI / 6.0) /* 30 deg */
#define SRM_SHIFT_RAD (M_PI / 12.0)  /* 15 deg between consecutive phases */
/* The chopper and the dwell test decide once per internal step; beyond this
 * rotation per step the commutation angles are no longer resolved. */
#define SRM_MAX_ROT_PER_STEP_RAD (0.5 * SRM_DEG)
#define SRM_MAX_STATS_STEPS 200000000LL

/* Polynomial coefficients of the three Fourier terms, built once from the
 * params so that the inner loop is pure Horner evaluation. */
struct srm_coef {
    double l[3][SRM_NPOLY];   /* L_j(i)   = sum l[j][n] i^n */
    double lam[3][SRM_NPOLY]; /* Lam_j(i) = i * sum lam[j][n] i^n */
    double m[3][SRM_NPOLY];   /* M_j(i)   = i^2 * sum m[j][n] i^n */
};

struct srm_model {
    struct srm_params p;
    struct srm_coef c;
    double v_set_mps;
    int64_t t0_ns;
    bool started;
    bool fixed_iref;           /* srm_torque_stats: i_ref = i_max, no speed loop */
    int64_t last_t_to_ns;
    double last_dt_sample_s;
    double t_rel_ns;           /* internal time relative to t0, ns */
    double theta_rad;          /* mechanical angle, wrapped to [0, 60 deg) */
    double cos_x, sin_x;       /* cos, sin of Nr theta_rad (cached between steps) */
    double i_a[IVES_NPHASE];
    bool chop_on[IVES_NPHASE];
    double integral_a;
    double i_ref_a;
    double peak_a;
    /* outputs at t_rel_ns, for the trapezoidal window averages */
    double now_radial[IVES_NPHASE];
    double now_torque;
    /* last published sample, reused as sample 0 of the next block */
    double last_radial[IVES_NPHASE];
    double last_torque;
    /* derived constants */
    double dt_int_ns;
    double theta_on_rad, theta_off_rad;
    double trig_on[2], trig_off[2];  /* cos, sin of Nr theta_on and Nr theta_off */
    double half_arc_sum_rad, max_overlap_rad;
};

static double srm_horner(const double *a, double x)
{
    return a[0] + x * (a[1] + x * (a[2] + x * a[3]));
}

static void srm_coef_build(const struct srm_params *p, struct srm_coef *c)
{
    for (int n = 0; n < SRM_NPOLY; n++) {
        double la = p->la_coef[n];
        double lm = p->lm_coef[n];
        double lu = n == 0 ? p->lu_h : 0.0;
        double l0 = 0.5 * (0.5 * (la + lu) + lm);   /* eq. 2 */
        double l1 = 0.5 * (la - lu);
        double l2 = 0.5 * (0.5 * (la + lu) - lm);
        double ln[3] = { l0, l1, l2 };
        for (int j = 0; j < 3; j++) {
            c->l[j][n] = ln[j];
            c->lam[j][n] = ln[j] / (n + 1);
            c->m[j][n] = ln[j] / ((n + 1) * (n + 2));
        }
    }
}

/* cx, c2x = cos(Nr theta), cos(2 Nr theta); sx, s2x likewise. */
static double srm_eval_l(const struct srm_coef *c, double cx, double c2x, double i)
{
    return srm_horner(c->l[0], i) - cx * srm_horner(c->l[1], i) + c2x * srm_horner(c->l[2], i);
}

static double srm_eval_psi(const struct srm_coef *c, double cx, double c2x, double i)
{
    return i * (srm_horner(c->lam[0], i) - cx * srm_horner(c->lam[1], i)
                + c2x * srm_horner(c->lam[2], i));
}

static double srm_eval_dpsi(const struct srm_coef *c, double sx, double s2x, double i)
{
    return SRM_NR * i * (sx * srm_horner(c->lam[1], i) - 2.0 * s2x * srm_horner(c->lam[2], i));
}

static double srm_eval_torque(const struct srm_coef *c, double sx, double s2x, double i)
{
    return SRM_NR * i * i * (sx * srm_horner(c->m[1], i) - 2.0 * s2x * srm_horner(c->m[2], i));
}

static double srm_wrap_pitch(double theta)
{
    double r = fmod(theta, SRM_PITCH_RAD);
    if (r < 0.0)
        r += SRM_PITCH_RAD;
    if (r >= SRM_PITCH_RAD)
        r = 0.0;
    return r;
}

/* theta per phase (already wrapped), in [0, pi/3) */
static double srm_overlap_wrapped(double half_arc_sum, double max_overlap, double theta)
{
    double from_aligned = fabs(theta - SRM_ALIGNED_RAD);
    double d = half_arc_sum - from_aligned;
    if (d < 0.0)
        return 0.0;
    return d > max_overlap ? max_overlap : d;
}

/* Phase k lags phase 0 by 15 deg mechanical = 90 deg electrical, so its
 * (cos, sin) of Nr theta_k is phase 0's rotated by -k pi/2. */
static void srm_phase_trig(double c, double s, int k, double *ck, double *sk)
{
    switch (k) {
    case 0: *ck = c; *sk = s; break;
    case 1: *ck = s; *sk = -c; break;
    case 2: *ck = -c; *sk = -s; break;
    default: *ck = -s; *sk = c; break;
    }
}

int srm_params_validate(const struct srm_params *p, struct ives_err *err)
{
    if (!p)
        return ives_err_set(err, "srm: params are NULL");
    for (int n = 0; n < SRM_NPOLY; n++) {
        /* the scenario keys are srm.la0..la3 and srm.lm0..lm3 */
        if (!ives_finite(p->la_coef[n]))
            return ives_err_set(err, "srm.la%d = %g H/A^%d: not finite", n, p->la_coef[n], n);
        if (!ives_finite(p->lm_coef[n]))
            return ives_err_set(err, "srm.lm%d = %g H/A^%d: not finite", n, p->lm_coef[n], n);
    }
    struct {
        const char *key;
        double value;
        const char *unit;
    } positive[] = {
        { "lu_h", p->lu_h, "H" },
        { "v_dc_v", p->v_dc_v, "V" },
        { "i_max_a", p->i_max_a, "A" },
        { "i_band_a", p->i_band_a, "A" },
        { "pole_arc_stator_deg", p->pole_arc_stator_deg, "deg" },
        { "pole_arc_rotor_deg", p->pole_arc_rotor_deg, "deg" },
        { "air_gap_m", p->air_gap_m, "m" },
        { "dt_us", p->dt_us, "us" },
    };
    for (size_t k = 0; k < sizeof positive / sizeof positive[0]; k++) {
        if (!ives_finite(positive[k].value) || positive[k].value <= 0.0)
            return ives_err_set(err, "srm.%s = %g %s: must be finite and positive",
                                positive[k].key, positive[k].value, positive[k].unit);
    }
    struct {
        const char *key;
        double value;
        const char *unit;
    } nonneg[] = {
        { "r_phase_ohm", p->r_phase_ohm, "ohm" },
        { "speed_kp", p->speed_kp, "A/(m/s)" },
        { "speed_ki", p->speed_ki, "A/m" },
    };
    for (size_t k = 0; k < sizeof nonneg / sizeof nonneg[0]; k++) {
        if (!ives_finite(nonneg[k].value) || nonneg[k].value < 0.0)
            return ives_err_set(err, "srm.%s = %g %s: must be finite and >= 0",
                                nonneg[k].key, nonneg[k].value, nonneg[k].unit);
    }
    if (p->i_band_a > p->i_max_a)
        return ives_err_set(err, "srm.i_band_a = %g A: wider than srm.i_max_a = %g A",
                            p->i_band_a, p->i_max_a);
    if (p->dt_us > 100.0)
        return ives_err_set(err, "srm.dt_us = %g us: above 100 us the chopping band "
                            "(srm.i_band_a) is not resolved", p->dt_us);
    if (!ives_finite(p->theta_on_deg) || p->theta_on_deg < 0.0 || p->theta_on_deg > 30.0)
        return ives_err_set(err, "srm.theta_on_deg = %g deg: must lie in [0, 30] "
                            "(unaligned .. aligned)", p->theta_on_deg);
    if (!ives_finite(p->theta_off_deg) || p->theta_off_deg < 0.0 || p->theta_off_deg > 30.0)
        return ives_err_set(err, "srm.theta_off_deg = %g deg: must lie in [0, 30] "
                            "(unaligned .. aligned)", p->theta_off_deg);
    if (p->theta_on_deg >= p->theta_off_deg)
        return ives_err_set(err, "srm.theta_on_deg = %g deg: must be below srm.theta_off_deg = %g deg",
                            p->theta_on_deg, p->theta_off_deg);
    if (p->pole_arc_stator_deg >= 45.0)
        return ives_err_set(err, "srm.pole_arc_stator_deg = %g deg: must be below the 45 deg "
                            "stator pole pitch", p->pole_arc_stator_deg);
    if (p->pole_arc_rotor_deg >= 60.0)
        return ives_err_set(err, "srm.pole_arc_rotor_deg = %g deg: must be below the 60 deg "
                            "rotor pole pitch", p->pole_arc_rotor_deg);
    if (0.5 * (p->pole_arc_stator_deg + p->pole_arc_rotor_deg) > 30.0)
        return ives_err_set(err, "srm.pole_arc_stator_deg + srm.pole_arc_rotor_deg = %g deg: "
                            "must not exceed 60 deg, or the poles overlap at the unaligned position",
                            p->pole_arc_stator_deg + p->pole_arc_rotor_deg);

    /* eq. 5 divides by L: it must stay positive wherever the drive can go */
    struct srm_coef c;
    srm_coef_build(p, &c);
    const int n_theta = 120, n_i = 64;
    for (int a = 0; a <= n_theta; a++) {
        double theta = SRM_PITCH_RAD * a / n_theta;
        double cx = cos(SRM_NR * theta), c2x = cos(2.0 * SRM_NR * theta);
        for (int b = 0; b <= n_i; b++) {
            double i = 2.0 * p->i_max_a * b / n_i;
            double l = srm_eval_l(&c, cx, c2x, i);
            if (!(l > 0.0))
                return ives_err_set(err, "srm.la0..la3/srm.lm0..lm3/srm.lu_h: inductance "
                                    "L(theta = %.1f deg, i = %.2f A) = %g H is not positive "
                                    "(checked for i up to 2 srm.i_max_a)",
                                    theta / SRM_DEG, i, l);
        }
    }
    return 0;
}

double srm_beta(int phase)
{
    if (phase < 0 || phase >= IVES_NPHASE)
        return NAN;
    return phase * 45.0 * SRM_DEG;
}

double srm_phase_angle(double theta_mech_rad, int phase)
{
    if (phase < 0 || phase >= IVES_NPHASE)
        return NAN;
    return srm_wrap_pitch(theta_mech_rad - phase * SRM_SHIFT_RAD);
}

double srm_inductance(const struct srm_params *p, double theta_rad, double i_a)
{
    struct srm_coef c;
    srm_coef_build(p, &c);
    double x = SRM_NR * theta_rad;
    return srm_eval_l(&c, cos(x), cos(2.0 * x), i_a);
}

double srm_flux(const struct srm_params *p, double theta_rad, double i_a)
{
    struct srm_coef c;
    srm_coef_build(p, &c);
    double x = SRM_NR * theta_rad;
    return srm_eval_psi(&c, cos(x), cos(2.0 * x), i_a);
}

double srm_dflux_dtheta(const struct srm_params *p, double theta_rad, double i_a)
{
    struct srm_coef c;
    srm_coef_build(p, &c);
    double x = SRM_NR * theta_rad;
    return srm_eval_dpsi(&c, sin(x), sin(2.0 * x), i_a);
}

double srm_phase_torque(const struct srm_params *p, double theta_rad, double i_a)
{
    struct srm_coef c;
    srm_coef_build(p, &c);
    double x = SRM_NR * theta_rad;
    return srm_eval_torque(&c, sin(x), sin(2.0 * x), i_a);
}

double srm_overlap(const struct srm_params *p, double theta_rad)
{
    double half = 0.5 * (p->pole_arc_stator_deg + p->pole_arc_rotor_deg) * SRM_DEG;
    double maxo = fmin(p->pole_arc_stator_deg, p->pole_arc_rotor_deg) * SRM_DEG;
    return srm_overlap_wrapped(half, maxo, srm_wrap_pitch(theta_rad));
}

double srm_radial_force(const struct srm_params *p, double theta_rad, double i_a)
{
    return -fabs(srm_phase_torque(p, theta_rad, i_a)) * srm_overlap(p, theta_rad) / p->air_gap_m;
}

static void srm_model_init(struct srm_model *m, const struct srm_params *p, double v_set_mps,
                           int64_t t0_ns)
{
    memset(m, 0, sizeof *m);
    m->p = *p;
    srm_coef_build(p, &m->c);
    m->v_set_mps = v_set_mps;
    m->t0_ns = t0_ns;
    m->dt_int_ns = p->dt_us * 1e3;
    m->theta_on_rad = p->theta_on_deg * SRM_DEG;
    m->theta_off_rad = p->theta_off_deg * SRM_DEG;
    m->trig_on[0] = cos(SRM_NR * m->theta_on_rad);
    m->trig_on[1] = sin(SRM_NR * m->theta_on_rad);
    m->trig_off[0] = cos(SRM_NR * m->theta_off_rad);
    m->trig_off[1] = sin(SRM_NR * m->theta_off_rad);
    m->half_arc_sum_rad = 0.5 * (p->pole_arc_stator_deg + p->pole_arc_rotor_deg) * SRM_DEG;
    m->max_overlap_rad = fmin(p->pole_arc_stator_deg, p->pole_arc_rotor_deg) * SRM_DEG;
    m->cos_x = 1.0;
    m->sin_x = 0.0;
    for (int k = 0; k < IVES_NPHASE; k++)
        m->chop_on[k] = true;
}

int srm_model_create(struct srm_model **out, const struct srm_params *p,
                     double v_set_mps, int64_t t0_ns, struct ives_err *err)
{
    if (!out)
        return ives_err_set(err, "srm: output pointer is NULL");
    *out = NULL;
    if (srm_params_validate(p, err) < 0)
        return -1;
    if (!ives_finite(v_set_mps))
        return ives_err_set(err, "srm: speed set point v_set = %g m/s is not finite", v_set_mps);
    struct srm_model *m = malloc(sizeof *m);
    if (!m)
        return ives_err_set(err, "srm: out of memory for the model");
    srm_model_init(m, p, v_set_mps, t0_ns);
    *out = m;
    return 0;
}

void srm_model_free(struct srm_model *m)
{
    free(m);
}

static void srm_set_angle(struct srm_model *m, double theta)
{
    m->theta_rad = srm_wrap_pitch(theta);
    m->cos_x = cos(SRM_NR * m->theta_rad);
    m->sin_x = sin(SRM_NR * m->theta_rad);
}

/* Next dwell boundary (theta_on or theta_off, any pole pitch) strictly
 * beyond the per-phase angle th in the direction of rotation; its wrapped
 * value goes to *b_wrapped. Returns the time to reach it, s (INFINITY if
 * omega = 0). */
static double srm_next_boundary(const struct srm_model *m, double th, double omega,
                                double *b_wrapped)
{
    const double base[2] = { m->theta_on_rad, m->theta_off_rad };
    double best = INFINITY;
    *b_wrapped = th;
    if (omega == 0.0)
        return INFINITY;
    for (int a = 0; a < 2; a++) {
        for (int turn = 0; turn < 2; turn++) {
            double b = base[a] + (omega > 0.0 ? turn : -turn) * SRM_PITCH_RAD;
            double t = (b - th) / omega;
            if (t > 0.0 && t < best) {
                best = t;
                *b_wrapped = base[a];
            }
        }
    }
    return best;
}

/* Heun step of eq. 5 for one phase between two angles given by their
 * (cos, sin) of Nr theta; the diodes keep the current >= 0. */
static double srm_heun(const struct srm_coef *c, double omega, double r, double u, double h,
                       double i, double ck0, double sk0, double ck1, double sk1)
{
    double c2k0 = 2.0 * ck0 * ck0 - 1.0, s2k0 = 2.0 * sk0 * ck0;
    double c2k1 = 2.0 * ck1 * ck1 - 1.0, s2k1 = 2.0 * sk1 * ck1;
    double f0 = (u - r * i - omega * srm_eval_dpsi(c, sk0, s2k0, i)) / srm_eval_l(c, ck0, c2k0, i);
    double ip = i + h * f0;
    if (ip < 0.0)
        ip = 0.0;
    double f1 = (u - r * ip - omega * srm_eval_dpsi(c, sk1, s2k1, ip)) / srm_eval_l(c, ck1, c2k1, ip);
    double inew = i + 0.5 * h * (f0 + f1);
    return inew < 0.0 ? 0.0 : inew;
}

/*
 * Advances phase k over h seconds from its angle th (wrapped), with the
 * (cos, sin) of Nr theta at both ends of the step. The step is split at
 * the turn-on/turn-off angles, which are crossed at a known time because
 * omega is held, and at the chopping thresholds, located by linear
 * interpolation of the current, so that commutation and chopping instants
 * do not carry an O(dt) timing error. The converter state of each sub-step
 * is decided from its start current and its mid angle (robust for either
 * direction of rotation) and held over it.
 */
static void srm_phase_advance(struct srm_model *m, int k, double omega, double h, double th,
                              double ck0, double sk0, double ck1, double sk1)
{
    const struct srm_coef *c = &m->c;
    double band_half = 0.5 * m->p.i_band_a;
    double i_ref = m->i_ref_a;
    double r = m->p.r_phase_ohm, vdc = m->p.v_dc_v;
    double i = m->i_a[k];
    double rem = h;
    /* a few events per step at most; past that, sub-steps are taken whole */
    for (int events = 0; rem > 0.0; events++) {
        double b_wrapped;
        double tb = srm_next_boundary(m, th, omega, &b_wrapped);
        double sub = rem, th_end, ce = ck1, se = sk1;
        bool at_boundary = tb < rem * (1.0 - 1e-12);
        if (at_boundary) {
            sub = tb;
            th_end = b_wrapped;
            const double *trig = b_wrapped == m->theta_on_rad ? m->trig_on : m->trig_off;
            ce = trig[0];
            se = trig[1];
        } else {
            th_end = srm_wrap_pitch(th + omega * rem);
        }
        double mid = srm_wrap_pitch(th + 0.5 * omega * sub);
        bool dwell = mid >= m->theta_on_rad && mid < m->theta_off_rad;
        double u;
        bool idle;
        if (dwell) {
            if (i_ref <= 0.0)
                m->chop_on[k] = false;
            else if (m->chop_on[k] && i >= i_ref + band_half)
                m->chop_on[k] = false;
            else if (!m->chop_on[k] && (i <= i_ref - band_half || i <= 0.0))
                m->chop_on[k] = true;
            u = m->chop_on[k] ? vdc : 0.0;   /* soft chopping: freewheel at 0 V */
            idle = !m->chop_on[k] && i <= 0.0;
        } else {
            m->chop_on[k] = true; /* each dwell starts with the switches closed */
            u = -vdc;             /* demagnetise through the diodes, then idle */
            idle = i <= 0.0;
        }
        double inew = idle ? 0.0 : srm_heun(c, omega, r, u, sub, i, ck0, sk0, ce, se);
        if (dwell && !idle && i_ref > 0.0 && events < 8) {
            double thr = m->chop_on[k] ? i_ref + band_half : i_ref - band_half;
            bool crosses = m->chop_on[k] ? (i < thr && inew > thr) : (i > thr && inew < thr);
            if (crosses) {
                double sub_e = sub * (thr - i) / (inew - i);
                double th_e = srm_wrap_pitch(th + omega * sub_e);
                double ce_e = cos(SRM_NR * th_e), se_e = sin(SRM_NR * th_e);
                i = srm_heun(c, omega, r, u, sub_e, i, ck0, sk0, ce_e, se_e);
                m->chop_on[k] = !m->chop_on[k];
                th = th_e;
                ck0 = ce_e;
                sk0 = se_e;
                rem -= sub_e;
                if (i > m->peak_a)
                    m->peak_a = i;
                continue;
            }
        }
        i = inew;
        if (i > m->peak_a)
            m->peak_a = i;
        th = th_end;
        ck0 = ce;
        sk0 = se;
        rem -= sub;
        if (!at_boundary)
            break;
    }
    m->i_a[k] = i;
}

/* One internal step of h seconds for all four phases, then the outputs
 * (T_k, N_k = |T_k| delta_k) at the new state. */
static void srm_advance(struct srm_model *m, double omega, double h)
{
    double th0 = m->theta_rad;
    double c0 = m->cos_x, s0 = m->sin_x;
    srm_set_angle(m, th0 + omega * h);
    double th1 = m->theta_rad;
    double c1 = m->cos_x, s1 = m->sin_x;

    m->now_torque = 0.0;
    for (int k = 0; k < IVES_NPHASE; k++) {
        double thk = th0 - k * SRM_SHIFT_RAD;
        if (thk < 0.0)
            thk += SRM_PITCH_RAD;
        double ck0, sk0, ck1, sk1;
        srm_phase_trig(c0, s0, k, &ck0, &sk0);
        srm_phase_trig(c1, s1, k, &ck1, &sk1);
        bool dwell0 = thk >= m->theta_on_rad && thk < m->theta_off_rad;
        double th1k = th1 - k * SRM_SHIFT_RAD;
        if (th1k < 0.0)
            th1k += SRM_PITCH_RAD;
        bool dwell1 = th1k >= m->theta_on_rad && th1k < m->theta_off_rad;
        /* an idle phase (no current, not excited over the whole step) is skipped */
        if (m->i_a[k] <= 0.0 && !dwell0 && !dwell1
            && fabs(omega) * h < m->theta_off_rad - m->theta_on_rad) {
            m->i_a[k] = 0.0;
            m->now_radial[k] = 0.0;
            continue;
        }
        srm_phase_advance(m, k, omega, h, thk, ck0, sk0, ck1, sk1);
        double i = m->i_a[k];
        if (i <= 0.0) {
            m->now_radial[k] = 0.0;
            continue;
        }
        double tk = srm_eval_torque(&m->c, sk1, 2.0 * sk1 * ck1, i);
        m->now_torque += tk;
        m->now_radial[k] = fabs(tk) * srm_overlap_wrapped(m->half_arc_sum_rad, m->max_overlap_rad, th1k);
    }
}

/*
 * Integrates from the model's time to t_end (ns relative to t0) and adds the
 * trapezoidal integral (unit * s) of the outputs over that span to acc.
 */
static void srm_integrate_to(struct srm_model *m, double omega, double t_end_rel_ns,
                             double acc_radial[IVES_NPHASE], double *acc_torque)
{
    while (m->t_rel_ns < t_end_rel_ns - 1e-6) {
        double step_ns = t_end_rel_ns - m->t_rel_ns;
        if (step_ns > m->dt_int_ns)
            step_ns = m->dt_int_ns;
        double prev_radial[IVES_NPHASE];
        memcpy(prev_radial, m->now_radial, sizeof prev_radial);
        double prev_torque = m->now_torque;
        double h = step_ns * 1e-9;
        srm_advance(m, omega, h);
        for (int k = 0; k < IVES_NPHASE; k++)
            acc_radial[k] += 0.5 * h * (prev_radial[k] + m->now_radial[k]);
        *acc_torque += 0.5 * h * (prev_torque + m->now_torque);
        m->t_rel_ns += step_ns;
    }
    m->t_rel_ns = t_end_rel_ns;
}

static void srm_speed_loop(struct srm_model *m, double v_mps, double dt_s)
{
    if (m->fixed_iref) {
        m->i_ref_a = m->p.i_max_a;
        return;
    }
    double e = m->v_set_mps - v_mps;
    double unsat = m->p.speed_kp * e + m->integral_a;
    double i_ref = unsat;
    if (i_ref < 0.0)
        i_ref = 0.0;
    if (i_ref > m->p.i_max_a)
        i_ref = m->p.i_max_a;
    m->i_ref_a = i_ref;
    /* anti-windup: freeze the integral while it would push further into saturation */
    bool windup = (unsat > m->p.i_max_a && e > 0.0) || (unsat < 0.0 && e < 0.0);
    if (!windup)
        m->integral_a += m->p.speed_ki * e * dt_s;
}

int srm_step(struct srm_model *m, double omega_radps, double v_mps,
             int64_t t_from_ns, int64_t t_to_ns, double dt_sample_s,
             struct ives_srm_block *out, struct ives_err *err)
{
    if (!m || !out)
        return ives_err_set(err, "srm_step: model or output block is NULL");
    if (!ives_finite(omega_radps))
        return ives_err_set(err, "srm_step: wheel speed omega = %g rad/s is not finite", omega_radps);
    if (!ives_finite(v_mps))
        return ives_err_set(err, "srm_step: vehicle speed v = %g m/s is not finite", v_mps);
    if (omega_radps < 0.0)
        return ives_err_set(err, "srm_step: omega = %g rad/s is negative: the drive commutates "
                            "for forward rotation only (theta_on/theta_off from unaligned)",
                            omega_radps);
    if (omega_radps * m->p.dt_us * 1e-6 > SRM_MAX_ROT_PER_STEP_RAD)
        return ives_err_set(err, "srm_step: omega = %g rad/s turns the rotor more than 0.5 deg "
                            "per internal step srm.dt_us = %g us", omega_radps, m->p.dt_us);
    if (!ives_finite(dt_sample_s) || dt_sample_s <= 0.0)
        return ives_err_set(err, "srm_step: sample spacing dt = %g s must be finite and positive",
                            dt_sample_s);
    if (t_to_ns <= t_from_ns)
        return ives_err_set(err, "srm_step: t_to = %lld ns must be after t_from = %lld ns",
                            (long long)t_to_ns, (long long)t_from_ns);
    double span_ns = (double)(t_to_ns - t_from_ns);
    double dt_ns = dt_sample_s * 1e9;
    double intervals = round(span_ns / dt_ns);
    if (intervals + 1.0 > IVES_BLOCK_MAX)
        return ives_err_set(err, "srm_step: %.0f samples of dt = %g s over [%lld, %lld] ns "
                            "exceed IVES_BLOCK_MAX = %d", intervals + 1.0, dt_sample_s,
                            (long long)t_from_ns, (long long)t_to_ns, IVES_BLOCK_MAX);
    if (intervals < 1.0 || fabs(intervals * dt_ns - span_ns) > 1.0)
        return ives_err_set(err, "srm_step: t_to - t_from = %.0f ns is not a multiple of the "
                            "sample spacing dt = %g s", span_ns, dt_sample_s);
    if (!m->started) {
        if (t_from_ns != m->t0_ns)
            return ives_err_set(err, "srm_step: first block starts at %lld ns, not at the "
                                "model's t0 = %lld ns", (long long)t_from_ns, (long long)m->t0_ns);
    } else {
        if (t_from_ns != m->last_t_to_ns)
            return ives_err_set(err, "srm_step: block starts at %lld ns but the previous one "
                                "ended at %lld ns (blocks must be contiguous)",
                                (long long)t_from_ns, (long long)m->last_t_to_ns);
        if (fabs(dt_sample_s - m->last_dt_sample_s) > 1e-9 * m->last_dt_sample_s)
            return ives_err_set(err, "srm_step: sample spacing changed from %g s to %g s",
                                m->last_dt_sample_s, dt_sample_s);
    }

    int count = (int)intervals + 1;
    double step_ns = span_ns / intervals;   /* exact sample spacing of this block */
    double half_ns = 0.5 * step_ns;
    double window_s = step_ns * 1e-9;
    double from_rel_ns = (double)(t_from_ns - m->t0_ns);

    srm_speed_loop(m, v_mps, span_ns * 1e-9);

    if (!m->started) {
        /* The drive starts half a window early with theta(t0) = 0, so that
         * sample 0 is already the average centred on t0. */
        m->t_rel_ns = from_rel_ns - half_ns;
        srm_set_angle(m, -omega_radps * half_ns * 1e-9);
        double acc_r[IVES_NPHASE] = { 0.0 }, acc_t = 0.0;
        srm_integrate_to(m, omega_radps, from_rel_ns + half_ns, acc_r, &acc_t);
        for (int k = 0; k < IVES_NPHASE; k++)
            m->last_radial[k] = acc_r[k] / window_s;
        m->last_torque = acc_t / window_s;
        m->started = true;
    }
    for (int k = 0; k < IVES_NPHASE; k++)
        out->radial_nm[0][k] = m->last_radial[k];
    out->torque_nm[0] = m->last_torque;
    for (int j = 1; j < count; j++) {
        double acc_r[IVES_NPHASE] = { 0.0 }, acc_t = 0.0;
        srm_integrate_to(m, omega_radps, from_rel_ns + j * step_ns + half_ns, acc_r, &acc_t);
        for (int k = 0; k < IVES_NPHASE; k++)
            out->radial_nm[j][k] = acc_r[k] / window_s;
        out->torque_nm[j] = acc_t / window_s;
    }
    for (int k = 0; k < IVES_NPHASE; k++) {
        if (!ives_finite(m->i_a[k]) || m->i_a[k] > 2.0 * m->p.i_max_a)
            return ives_err_set(err, "srm_step: phase %d current %g A at t = %lld ns is beyond "
                                "2 srm.i_max_a = %g A, where the inductance fit was checked "
                                "(regenerative runaway at omega = %g rad/s?)", k, m->i_a[k],
                                (long long)t_to_ns, 2.0 * m->p.i_max_a, omega_radps);
        m->last_radial[k] = out->radial_nm[count - 1][k];
    }
    m->last_torque = out->torque_nm[count - 1];
    m->last_t_to_ns = t_to_ns;
    m->last_dt_sample_s = dt_sample_s;

    out->t_ns = t_to_ns;
    out->dt_s = dt_sample_s;
    out->count = count;
    out->i_ref_a = m->i_ref_a;
    return 0;
}

double srm_peak_current(const struct srm_model *m)
{
    return m->peak_a;
}

double srm_phase_current(const struct srm_model *m, int phase)
{
    if (phase < 0 || phase >= IVES_NPHASE)
        return NAN;
    return m->i_a[phase];
}

int srm_torque_stats(const struct srm_params *p, double omega_radps,
                     double theta_on_deg, double theta_off_deg, int revolutions,
                     double *t_mean_nm, double *t_std_nm, struct ives_err *err)
{
    if (!p || !t_mean_nm || !t_std_nm)
        return ives_err_set(err, "srm_torque_stats: NULL argument");
    if (!ives_finite(omega_radps) || omega_radps <= 0.0)
        return ives_err_set(err, "srm_torque_stats: omega = %g rad/s must be finite and positive",
                            omega_radps);
    if (revolutions < 1)
        return ives_err_set(err, "srm_torque_stats: revolutions = %d must be >= 1", revolutions);
    struct srm_params q = *p;
    q.theta_on_deg = theta_on_deg;
    q.theta_off_deg = theta_off_deg;
    if (srm_params_validate(&q, err) < 0)
        return ives_err_prefix(err, "srm_torque_stats: ");
    if (omega_radps * q.dt_us * 1e-6 > SRM_MAX_ROT_PER_STEP_RAD)
        return ives_err_set(err, "srm_torque_stats: omega = %g rad/s turns the rotor more than "
                            "0.5 deg per internal step srm.dt_us = %g us", omega_radps, q.dt_us);
    double h = q.dt_us * 1e-6;
    double rev_s = 2.0 * M_PI / omega_radps;
    long long n_settle = (long long)ceil(rev_s / h);
    long long n_meas = llround(revolutions * rev_s / h);
    if (n_settle + n_meas > SRM_MAX_STATS_STEPS)
        return ives_err_set(err, "srm_torque_stats: %lld internal steps requested "
                            "(omega = %g rad/s, %d revolutions): limit is %lld",
                            n_settle + n_meas, omega_radps, revolutions, SRM_MAX_STATS_STEPS);

    struct srm_model *m = malloc(sizeof *m);
    if (!m)
        return ives_err_set(err, "srm_torque_stats: out of memory for the model");
    srm_model_init(m, &q, 0.0, 0);
    m->fixed_iref = true;
    m->i_ref_a = q.i_max_a;
    int rc = 0;
    for (long long n = 0; n < n_settle; n++)
        srm_advance(m, omega_radps, h);
    /* Welford: the mean torque is small against its ripple at some angles */
    double mean = 0.0, m2 = 0.0;
    for (long long n = 0; n < n_meas; n++) {
        srm_advance(m, omega_radps, h);
        double t = m->now_torque;
        double d = t - mean;
        mean += d / (double)(n + 1);
        m2 += d * (t - mean);
    }
    if (m->peak_a > 2.0 * q.i_max_a) {
        rc = ives_err_set(err, "srm_torque_stats: peak phase current %g A is beyond 2 srm.i_max_a "
                          "= %g A, where the inductance fit was checked (theta_on = %g deg, "
                          "theta_off = %g deg, omega = %g rad/s)", m->peak_a, 2.0 * q.i_max_a,
                          theta_on_deg, theta_off_deg, omega_radps);
        goto out_free_model;
    }
    if (!ives_finite(mean) || !ives_finite(m2)) {
        rc = ives_err_set(err, "srm_torque_stats: torque became non-finite at theta_on = %g deg, "
                          "theta_off = %g deg, omega = %g rad/s", theta_on_deg, theta_off_deg,
                          omega_radps);
        goto out_free_model;
    }
    *t_mean_nm = mean;
    *t_std_nm = sqrt(m2 / (double)n_meas);
out_free_model:
    free(m);
    return rc;
}
