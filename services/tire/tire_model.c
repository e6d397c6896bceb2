/*
 * tire_model: vertical contact force of the frequency-compatible tyre (paper
 * eqs. 12-18) and the magic-formula longitudinal friction (eq. 10's F_x).
 *
 * Coordinates: z_t is the tyre ring's displacement from static equilibrium,
 * up positive; the road elevation z_r is up positive; the ring centre stands
 * at R_t - rho0 + z_t above the road datum. F_tz is the force of the road on
 * the tyre, up positive, never negative.
 *  - RRM, eq. 12-14: rho = rho0 + z_r(x) - z_t + q_V1 omega^2,
 *    F_tzc = c3 rho^3 + c2 rho^2 + c1 rho for rho > 0. c1, c3 are eq. 14 as
 *    printed; c2 is the series inversion of the total tyre law (the printed
 *    q_Fzr2 is dimensionally inconsistent), see docs/model.md.
 *  - FRM, eq. 15-17: N_tr radial elements at the midpoints of
 *    [-alpha_c, alpha_c], alpha_c = asin(sigma_c / R_t), deflection
 *    gamma_i = R_t - (ring centre height - q(d_i)) / cos alpha_i, force
 *    max(0, k gamma + c min(1, gamma/ramp) gamma_dot) cos alpha_i, gamma > 0.
 *  - eq. 18: F_tz = F_tzc + F_tzp.
 * Units: m, s, rad/s, N, N/m, N*s/m.
 */
#include "tire_model.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

/* Below this |v| the slip denominator is held, so slip stays finite at standstill. */
#define TIRE_SLIP_V_MIN_MPS 0.1
#define TIRE_N_TR_MAX 1000
#define TIRE_RHO0_MAX_ITER 300

struct tire_model {
    struct tire_params p;
    double k_t;            /* sidewall stiffness, N/m */
    double r_t;            /* rolling radius, m */
    double static_load_n;
    double omega0_radps;
    double rho0_m;
    double c1_spring;      /* q_Fzr1 at omega = 0, N/m (TIRE_SPRING) */
    double omega_limit;    /* |omega| at which k_t = q_Fz1 (1 + q_V2 |omega|), rad/s */
    int n_el;              /* radial elements actually used (0 unless TIRE_FCT) */
    double *cos_alpha;     /* cos alpha_i */
    double *road_offset_m; /* d_i - x = sqrt(R_t^2 - sigma_c^2) tan alpha_i, m */
};

void tire_rrm_coefficients(const struct tire_params *p, double k_t, double omega_radps,
                           double q[3])
{
    double s = 1.0 + p->q_v2 * fabs(omega_radps);
    double a = p->q_fz1 * s;
    double b = p->q_fz2 * s;
    double den = k_t - a;
    double c1 = k_t * a / den;
    /* Third-order inversion of F = a rho_tot + b rho_tot^2 with rho_tot = rho + F/k_t. */
    double c2 = b * k_t * k_t * k_t / (den * den * den);
    double c3 = 2.0 * k_t * c2 * b / (den * den);
    q[0] = c1;
    q[1] = c2;
    q[2] = c3;
}

static int tire_check_speed(const struct tire_model *m, double omega_radps, struct ives_err *err)
{
    if (m->p.model == TIRE_SPRING)
        return 0;
    if (!(fabs(omega_radps) < m->omega_limit))
        return ives_err_set(err,
            "tire: wheel speed %.6g rad/s makes q_Fz1 (1 + q_V2 |omega|) = %.6g N/m reach "
            "the sidewall stiffness k_t = %.6g N/m (eq. 14 is singular beyond %.6g rad/s)",
            omega_radps, m->p.q_fz1 * (1.0 + m->p.q_v2 * fabs(omega_radps)), m->k_t,
            m->omega_limit);
    return 0;
}

/*
 * Elevation and slope of the window at x in one index computation: the same
 * linear interpolation as ives_road_window_elevation and the same central
 * difference over x +- dx as ives_road_window_slope (equal up to rounding),
 * three times cheaper. Near the window ends, and for the error message, it
 * defers to those functions.
 */
static int tire_road_sample(const struct ives_road_window *w, double x, double *z,
                            double *slope, struct ives_err *err)
{
    if (w->count >= 4 && w->dx_m > 0.0) {
        double s = (x - w->x0_m) / w->dx_m;
        if (s >= 1.0 && s < (double)(w->count - 2)) {
            int i = (int)s;
            double f = s - (double)i;
            const double *zz = w->z_m;
            double z0 = zz[i] + f * (zz[i + 1] - zz[i]);
            double zb = zz[i - 1] + f * (zz[i] - zz[i - 1]);
            double za = zz[i + 1] + f * (zz[i + 2] - zz[i + 1]);
            *z = z0;
            *slope = (za - zb) / (2.0 * w->dx_m);
            return 0;
        }
    }
    if (ives_road_window_elevation(w, x, z, err) < 0 ||
        ives_road_window_slope(w, x, slope, err) < 0)
        return -1;
    return 0;
}

/*
 * The force at deflection offset rho0 (a trial value during creation). The
 * caller checks the wheel speed. Errors carry the window's message unprefixed.
 */
static int tire_force_core(const struct tire_model *m, double rho0, double z_t, double zdot_t,
                           double x, double v, double omega,
                           const struct ives_road_window *road,
                           struct tire_force_parts *out, struct ives_err *err)
{
    memset(out, 0, sizeof *out);
    double zr;
    if (ives_road_window_elevation(road, x, &zr, err) < 0)
        return -1;
    out->zr_m = zr;

    if (m->p.model == TIRE_SPRING) {
        double rho = rho0 + zr - z_t;
        out->rho_m = rho;
        if (rho > 0.0) {
            out->fzc_n = m->c1_spring * rho;
            out->dfzc_dz = -m->c1_spring;
        }
        return 0;
    }

    double q[3];
    tire_rrm_coefficients(&m->p, m->k_t, omega, q);
    double rho = rho0 + zr - z_t + m->p.q_v1 * omega * omega;
    out->rho_m = rho;
    if (rho > 0.0) {
        out->fzc_n = ((q[2] * rho + q[1]) * rho + q[0]) * rho;
        out->dfzc_dz = -((3.0 * q[2] * rho + 2.0 * q[1]) * rho + q[0]);
    }

    if (m->n_el == 0)
        return 0;

    double ring_height = m->r_t - rho0 + z_t;
    double k = m->p.k_trd, c = m->p.c_trd, ramp = m->p.damping_ramp_m;
    for (int i = 0; i < m->n_el; i++) {
        double d = x + m->road_offset_m[i];
        double qd, slope;
        if (tire_road_sample(road, d, &qd, &slope, err) < 0)
            return -1;
        double ca = m->cos_alpha[i];
        double gamma = m->r_t - (ring_height - qd) / ca;
        if (!(gamma > 0.0))
            continue;
        out->elements_in_contact++;
        double gamma_dot = -(zdot_t - slope * v) / ca;
        /* Damping fades in with compression so the element force starts at 0. */
        bool in_ramp = gamma < ramp;
        double w = in_ramp ? gamma / ramp : 1.0;
        double radial = k * gamma + c * w * gamma_dot;
        if (!(radial > 0.0))
            continue;  /* an element pushes, never pulls */
        out->fzp_n += radial * ca;
        /* d gamma/dz_t = d gamma_dot/dzdot_t = -1/cos alpha; the cos alpha cancels. */
        out->dfzp_dz -= k + (in_ramp ? c * gamma_dot / ramp : 0.0);
        out->dfzp_dzdot -= c * w;
    }
    return 0;
}

static int tire_check_input(const struct tire_contact_input *in,
                            const struct ives_road_window *road, struct ives_err *err)
{
    if (!in || !road)
        return ives_err_set(err, "tire: contact input or road window is missing");
    if (!ives_finite(in->x_m) || !ives_finite(in->z_t_m) || !ives_finite(in->zdot_t_mps) ||
        !ives_finite(in->v_mps) || !ives_finite(in->omega_radps))
        return ives_err_set(err,
            "tire: contact input is not finite (x %g m, z_t %g m, zdot_t %g m/s, "
            "v %g m/s, omega %g rad/s)", in->x_m, in->z_t_m, in->zdot_t_mps,
            in->v_mps, in->omega_radps);
    return 0;
}

int tire_vertical_force_parts(const struct tire_model *m, const struct tire_contact_input *in,
                              const struct ives_road_window *road,
                              struct tire_force_parts *out, struct ives_err *err)
{
    if (tire_check_input(in, road, err) < 0 || tire_check_speed(m, in->omega_radps, err) < 0)
        return -1;
    if (tire_force_core(m, m->rho0_m, in->z_t_m, in->zdot_t_mps, in->x_m, in->v_mps,
                        in->omega_radps, road, out, err) < 0)
        return ives_err_prefix(err, "tire: ");
    return 0;
}

int tire_vertical_force(const struct tire_model *m, const struct tire_contact_input *in,
                        const struct ives_road_window *road,
                        double *fz_n, double *dfz_dz, double *dfz_dzdot, double *zr_m,
                        struct ives_err *err)
{
    struct tire_force_parts parts;
    if (tire_vertical_force_parts(m, in, road, &parts, err) < 0)
        return -1;
    if (fz_n)
        *fz_n = parts.fzc_n + parts.fzp_n;
    if (dfz_dz)
        *dfz_dz = parts.dfzc_dz + parts.dfzp_dz;
    if (dfz_dzdot)
        *dfz_dzdot = parts.dfzp_dzdot;
    if (zr_m)
        *zr_m = parts.zr_m;
    return 0;
}

static int tire_check_params(const struct tire_params *p, double k_t, double r_t,
                             double static_load_n, double omega0_radps, struct ives_err *err)
{
    if (p->model != TIRE_SPRING && p->model != TIRE_RRM && p->model != TIRE_FCT)
        return ives_err_set(err, "tire.model %d is not spring, rrm or fct", p->model);
    if (!(ives_finite(k_t) && k_t > 0.0))
        return ives_err_set(err, "plant.k_t (tyre sidewall stiffness) = %g N/m must be finite and positive", k_t);
    if (!(ives_finite(r_t) && r_t > 0.0))
        return ives_err_set(err, "wheel.r_t (rolling radius) = %g m must be finite and positive", r_t);
    if (!(ives_finite(static_load_n) && static_load_n > 0.0))
        return ives_err_set(err, "tire: static load %g N must be finite and positive", static_load_n);
    if (!ives_finite(omega0_radps))
        return ives_err_set(err, "tire: initial wheel speed %g rad/s is not finite",
                            omega0_radps);
    if (!(ives_finite(p->q_v1) && p->q_v1 >= 0.0))
        return ives_err_set(err, "tire.q_v1 = %g m*s^2 must be finite and >= 0", p->q_v1);
    if (!(ives_finite(p->q_v2) && p->q_v2 >= 0.0))
        return ives_err_set(err, "tire.q_v2 = %g s must be finite and >= 0", p->q_v2);
    if (!(ives_finite(p->q_fz1) && p->q_fz1 > 0.0))
        return ives_err_set(err, "tire.q_fz1 = %g N/m must be finite and positive", p->q_fz1);
    if (!(ives_finite(p->q_fz2) && p->q_fz2 >= 0.0))
        return ives_err_set(err, "tire.q_fz2 = %g N/m^2 must be finite and >= 0", p->q_fz2);
    if (!(p->q_fz1 < k_t))
        return ives_err_set(err,
            "tire.q_fz1 = %g N/m must be below the sidewall stiffness plant.k_t = %g N/m (eq. 14)",
            p->q_fz1, k_t);
    if (!ives_finite(p->mf_b) || !ives_finite(p->mf_c) || !ives_finite(p->mf_d) ||
        !ives_finite(p->mf_e))
        return ives_err_set(err, "tire.mf_b, mf_c, mf_d, mf_e (%g, %g, %g, %g): not all finite",
                            p->mf_b, p->mf_c, p->mf_d, p->mf_e);
    if (p->model != TIRE_FCT)
        return 0;
    if (p->n_tr < 1 || p->n_tr > TIRE_N_TR_MAX)
        return ives_err_set(err, "tire.n_tr = %d must be in 1..%d", p->n_tr, TIRE_N_TR_MAX);
    if (!(ives_finite(p->sigma_c_m) && p->sigma_c_m > 0.0 && p->sigma_c_m < r_t))
        return ives_err_set(err, "tire.sigma_c_m = %g m must be in (0, wheel.r_t = %g m)",
                            p->sigma_c_m, r_t);
    if (!(ives_finite(p->k_trd) && p->k_trd >= 0.0))
        return ives_err_set(err, "tire.k_trd = %g N/m must be finite and >= 0", p->k_trd);
    if (!(ives_finite(p->c_trd) && p->c_trd >= 0.0))
        return ives_err_set(err, "tire.c_trd = %g N*s/m must be finite and >= 0", p->c_trd);
    if (!(ives_finite(p->damping_ramp_m) && p->damping_ramp_m > 0.0))
        return ives_err_set(err, "tire.damping_ramp_m = %g m must be finite and positive",
                            p->damping_ramp_m);
    return 0;
}

/* F_tz on a flat road at rest at omega0 as a function of the trial rho0,
 * and dF/drho0 (= -dF/dz_t: rho0 and z_t enter only as rho0 - z_t). */
static int tire_static_force(const struct tire_model *m, const struct ives_road_window *flat,
                             double rho0, double *f, double *df, struct ives_err *err)
{
    struct tire_force_parts parts;
    if (tire_force_core(m, rho0, 0.0, 0.0, 0.0, 0.0, m->omega0_radps, flat, &parts, err) < 0)
        return ives_err_prefix(err, "tire: static deflection: ");
    *f = parts.fzc_n + parts.fzp_n;
    *df = -(parts.dfzc_dz + parts.dfzp_dz);
    return 0;
}

/* Safeguarded Newton on a bracket: F(rho0) is continuous and non-decreasing. */
static int tire_solve_rho0(struct tire_model *m, struct ives_err *err)
{
    int rc = -1;
    struct ives_road_window *flat = calloc(1, sizeof *flat);
    if (!flat)
        return ives_err_set(err, "tire: out of memory for the flat road window");
    flat->x0_m = -2.0 * m->r_t;
    flat->dx_m = m->r_t;
    flat->count = 5;

    double w = m->static_load_n;
    /* At lo every deflection is <= 0, so F = 0 < W. */
    double lo = -(m->p.q_v1 * m->omega0_radps * m->omega0_radps);
    double hi = 0.5 * m->r_t;
    double f = 0.0, df = 0.0;
    if (tire_static_force(m, flat, hi, &f, &df, err) < 0)
        goto out_free_flat;
    if (!(f >= w)) {
        ives_err_set(err,
            "tire: static load %g N exceeds the contact force %g N at a deflection of "
            "R_t/2 = %g m", w, f, hi);
        goto out_free_flat;
    }
    double r = 0.5 * (lo + hi);
    for (int it = 0; it < TIRE_RHO0_MAX_ITER; it++) {
        if (tire_static_force(m, flat, r, &f, &df, err) < 0)
            goto out_free_flat;
        double res = f - w;
        if (fabs(res) <= 1e-13 * w) {
            m->rho0_m = r;
            rc = 0;
            goto out_free_flat;
        }
        if (res < 0.0)
            lo = r;
        else
            hi = r;
        if (hi - lo <= 4.0 * 2.2e-16 * fabs(hi)) {
            m->rho0_m = r;
            rc = 0;
            goto out_free_flat;
        }
        double next = df > 0.0 ? r - res / df : NAN;
        if (!(next > lo && next < hi))
            next = 0.5 * (lo + hi);
        r = next;
    }
    ives_err_set(err, "tire: static deflection did not converge in %d iterations",
                 TIRE_RHO0_MAX_ITER);
out_free_flat:
    free(flat);
    return rc;
}

int tire_model_create(struct tire_model **out, const struct tire_params *p,
                      double k_t, double r_t, double static_load_n, double omega0_radps,
                      struct ives_err *err)
{
    if (!out || !p)
        return ives_err_set(err, "tire: output pointer or parameters are missing");
    *out = NULL;
    if (tire_check_params(p, k_t, r_t, static_load_n, omega0_radps, err) < 0)
        return -1;
    struct tire_model *m = calloc(1, sizeof *m);
    if (!m)
        return ives_err_set(err, "tire: out of memory");
    m->p = *p;
    m->k_t = k_t;
    m->r_t = r_t;
    m->static_load_n = static_load_n;
    m->omega0_radps = omega0_radps;
    m->omega_limit = p->q_v2 > 0.0 ? (k_t / p->q_fz1 - 1.0) / p->q_v2 : INFINITY;
    double q0[3];
    tire_rrm_coefficients(p, k_t, 0.0, q0);
    m->c1_spring = q0[0];
    if (tire_check_speed(m, omega0_radps, err) < 0)
        goto out_free_model;

    if (p->model == TIRE_FCT) {
        m->n_el = p->n_tr;
        m->cos_alpha = malloc((size_t)m->n_el * sizeof *m->cos_alpha);
        m->road_offset_m = malloc((size_t)m->n_el * sizeof *m->road_offset_m);
        if (!m->cos_alpha || !m->road_offset_m) {
            ives_err_set(err, "tire: out of memory for %d radial elements", m->n_el);
            goto out_free_model;
        }
        double alpha_c = asin(p->sigma_c_m / r_t);
        double chord = sqrt(r_t * r_t - p->sigma_c_m * p->sigma_c_m);
        for (int i = 0; i < m->n_el; i++) {
            /* Midpoints of N_tr equal sectors, symmetric about the vertical. */
            double alpha = -alpha_c + (2.0 * i + 1.0) * alpha_c / m->n_el;
            m->cos_alpha[i] = cos(alpha);
            m->road_offset_m[i] = chord * tan(alpha);
        }
    }
    if (tire_solve_rho0(m, err) < 0)
        goto out_free_model;
    *out = m;
    return 0;
out_free_model:
    tire_model_free(m);
    return -1;
}

void tire_model_free(struct tire_model *m)
{
    if (!m)
        return;
    free(m->cos_alpha);
    free(m->road_offset_m);
    free(m);
}

double tire_static_deflection(const struct tire_model *m)
{
    return m->rho0_m;
}

double tire_static_load(const struct tire_model *m)
{
    return m->static_load_n;
}

double tire_slip(const struct tire_model *m, double omega_radps, double v_mps)
{
    return (omega_radps * m->r_t - v_mps) / fmax(fabs(v_mps), TIRE_SLIP_V_MIN_MPS);
}

/* dk/domega (s/rad) and dk/dv (s/m) of tire_slip. */
static void tire_slip_partials(const struct tire_model *m, double omega_radps, double v_mps,
                               double *dk_domega, double *dk_dv)
{
    double av = fabs(v_mps);
    if (av > TIRE_SLIP_V_MIN_MPS) {
        double num = omega_radps * m->r_t - v_mps;
        *dk_domega = m->r_t / av;
        *dk_dv = -1.0 / av - num * (v_mps > 0.0 ? 1.0 : -1.0) / (av * av);
    } else {
        *dk_domega = m->r_t / TIRE_SLIP_V_MIN_MPS;
        *dk_dv = -1.0 / TIRE_SLIP_V_MIN_MPS;
    }
}

double tire_mf_mu(const struct tire_params *p, double slip, double *dmu_dslip)
{
    double bk = p->mf_b * slip;
    double phi = bk - p->mf_e * (bk - atan(bk));
    double arg = p->mf_c * atan(phi);
    if (dmu_dslip) {
        double dphi = p->mf_b * (1.0 - p->mf_e + p->mf_e / (1.0 + bk * bk));
        *dmu_dslip = p->mf_d * cos(arg) * p->mf_c / (1.0 + phi * phi) * dphi;
    }
    return p->mf_d * sin(arg);
}

int tire_compute_block(const struct tire_model *m, const struct ives_plant_state *ref,
                       const struct ives_road_window *road, int64_t t_start_ns,
                       double dt_s, int count, struct ives_tire_block *out,
                       struct ives_err *err)
{
    if (!ref || !road || !out)
        return ives_err_set(err, "tire: block needs the plant state, road window and output");
    if (count < 1 || count > IVES_BLOCK_MAX)
        return ives_err_set(err, "tire: block count %d must be in 1..%d", count,
                            IVES_BLOCK_MAX);
    if (!(ives_finite(dt_s) && dt_s > 0.0))
        return ives_err_set(err, "tire: block sample spacing dt = %g s must be positive", dt_s);
    if (!ives_finite(ref->x_m) || !ives_finite(ref->v_mps) || !ives_finite(ref->omega_radps) ||
        !ives_finite(ref->z_t_m) || !ives_finite(ref->zdot_t_mps))
        return ives_err_set(err,
            "tire: plant state at t = %lld ns is not finite (x %g, v %g, omega %g, z_t %g, "
            "zdot_t %g)", (long long)ref->t_ns, ref->x_m, ref->v_mps, ref->omega_radps,
            ref->z_t_m, ref->zdot_t_mps);
    if (tire_check_speed(m, ref->omega_radps, err) < 0)
        return -1;

    out->t_ns = t_start_ns;
    out->dt_s = dt_s;
    out->count = count;
    double lead_s = (double)(t_start_ns - ref->t_ns) * 1e-9;
    for (int j = 0; j < count; j++) {
        double since_ref_s = lead_s + j * dt_s;
        double x = ref->x_m + ref->v_mps * since_ref_s;
        double z = ref->z_t_m + ref->zdot_t_mps * since_ref_s;
        struct tire_force_parts parts;
        if (tire_force_core(m, m->rho0_m, z, ref->zdot_t_mps, x, ref->v_mps,
                            ref->omega_radps, road, &parts, err) < 0)
            return ives_err_prefix(err, "tire: block sample %d of %d (t = %.9f s): ", j,
                                   count, (double)t_start_ns * 1e-9 + j * dt_s);
        out->fz_n[j] = parts.fzc_n + parts.fzp_n;
        out->dfz_dz[j] = parts.dfzc_dz + parts.dfzp_dz;
        out->dfz_dzdot[j] = parts.dfzp_dzdot;
        out->z_ref_m[j] = z;
        out->zdot_ref_mps[j] = ref->zdot_t_mps;
        out->zr_m[j] = parts.zr_m;
    }

    double dmu_dk, dk_domega, dk_dv;
    double k = tire_slip(m, ref->omega_radps, ref->v_mps);
    out->mu_x = tire_mf_mu(&m->p, k, &dmu_dk);
    tire_slip_partials(m, ref->omega_radps, ref->v_mps, &dk_domega, &dk_dv);
    out->dmu_domega = dmu_dk * dk_domega;
    out->dmu_dv = dmu_dk * dk_dv;
    out->omega_ref = ref->omega_radps;
    out->v_ref = ref->v_mps;
    return 0;
}
