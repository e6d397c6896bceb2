/*
 * test_tire: the tyre contact force (paper eqs. 12-18) and the magic formula.
 * Checks the physics that could be wrong: static equilibrium, the eq. 14
 * series inversion, continuity and sign of F_tz through lift-off and element
 * onsets, symmetry of the FRM, analytic derivatives, the magic formula's
 * shape, and the block prediction along the road. Units: m, s, N.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ives_scenario.h"
#include "ives_test.h"
#include "tire_model.h"

#define K_T 1.8e6
#define R_T 0.316
#define STATIC_LOAD (395.15 * 9.81)

static struct ives_road_window *window_new(double x0, double dx, int count)
{
    struct ives_road_window *w = calloc(1, sizeof *w);
    if (!w)
        return NULL;
    w->x0_m = x0;
    w->dx_m = dx;
    w->count = count;
    return w;
}

static void window_sine(struct ives_road_window *w, double amp, double wavelength)
{
    for (int i = 0; i < w->count; i++)
        w->z_m[i] = amp * sin(2.0 * M_PI * (w->x0_m + i * w->dx_m) / wavelength);
}

static struct tire_model *make_model(int kind, double omega0)
{
    struct tire_params p;
    p = ives_test_defaults()->tire;
    p.model = kind;
    struct tire_model *m = NULL;
    struct ives_err err = {{0}, 0};
    if (tire_model_create(&m, &p, K_T, R_T, STATIC_LOAD, omega0, &err) < 0) {
        fprintf(stderr, "tire_model_create: %s\n", err.msg);
        return NULL;
    }
    return m;
}

static double force(const struct tire_model *m, const struct ives_road_window *road,
                    double x, double z, double zdot, double v, double omega,
                    struct tire_force_parts *parts)
{
    struct tire_contact_input in = {x, z, zdot, v, omega};
    struct tire_force_parts tmp;
    struct ives_err err = {{0}, 0};
    if (!parts)
        parts = &tmp;
    /* zeros, not stack garbage, for callers that read parts after a failure */
    memset(parts, 0, sizeof *parts);
    if (tire_vertical_force_parts(m, &in, road, parts, &err) < 0) {
        fprintf(stderr, "tire_vertical_force_parts: %s\n", err.msg);
        return NAN;
    }
    return parts->fzc_n + parts->fzp_n;
}

/* At z_t = 0 on a flat road the tyre carries exactly the static load. */
static void test_static_equilibrium(void)
{
    struct ives_road_window *flat = window_new(-2.0, 0.01, 401);
    const int kinds[3] = {TIRE_SPRING, TIRE_RRM, TIRE_FCT};
    const double omegas[2] = {0.0, 40.0 / R_T};
    for (int k = 0; k < 3; k++) {
        for (int o = 0; o < 2; o++) {
            struct tire_model *m = make_model(kinds[k], omegas[o]);
            CHECK(m != NULL, "create model %d", kinds[k]);
            if (!m)
                continue;
            double f = force(m, flat, 0.3, 0.0, 0.0, omegas[o] * R_T, omegas[o], NULL);
            CHECK(fabs(f - STATIC_LOAD) <= 1e-9 * STATIC_LOAD,
                  "model %d omega %g: F(0) = %.12g vs %.12g", kinds[k], omegas[o], f,
                  STATIC_LOAD);
            CHECK(tire_static_load(m) == STATIC_LOAD, "static load stored");
            double rho0 = tire_static_deflection(m);
            CHECK(rho0 > 0.005 && rho0 < 0.05, "rho0 = %g m is a plausible deflection", rho0);
            if (kinds[k] == TIRE_SPRING) {
                struct tire_params p;
                double q[3];
                p = ives_test_defaults()->tire;
                tire_rrm_coefficients(&p, K_T, 0.0, q);
                CHECK_NEAR(rho0, STATIC_LOAD / q[0], 1e-12, "spring rho0 = W / q_Fzr1(0)");
            }
            tire_model_free(m);
        }
    }
    /* The centrifugal growth q_V1 omega^2 takes over part of rho0 at speed. */
    struct tire_model *m0 = make_model(TIRE_RRM, 0.0);
    struct tire_model *m1 = make_model(TIRE_RRM, 126.0);
    if (m0 && m1) {
        struct tire_params p;
        p = ives_test_defaults()->tire;
        CHECK(tire_static_deflection(m1) < tire_static_deflection(m0) - 0.5 * p.q_v1 * 126.0 * 126.0,
              "rho0 at speed (%g) smaller than at rest (%g)", tire_static_deflection(m1),
              tire_static_deflection(m0));
    }
    tire_model_free(m0);
    tire_model_free(m1);
    free(flat);
}

/* Eq. 14: the residual polynomial in series with k_t reproduces the total
 * tyre law q_Fz1 s rho + q_Fz2 s rho^2 up to third order. */
static void test_rrm_series_inversion(void)
{
    struct tire_params p;
    p = ives_test_defaults()->tire;
    const double omegas[2] = {0.0, 150.0};
    for (int o = 0; o < 2; o++) {
        double q[3];
        tire_rrm_coefficients(&p, K_T, omegas[o], q);
        double s = 1.0 + p.q_v2 * fabs(omegas[o]);
        double a = p.q_fz1 * s, b = p.q_fz2 * s, den = K_T - a;
        /* c1 and c3 are the printed eq. 14; c2 the printed form with one k_t moved. */
        CHECK_NEAR(q[0], K_T * a / den, 1e-9 * q[0], "c1 = printed q_Fzr1");
        CHECK_NEAR(q[2], 2.0 * K_T * q[1] * p.q_fz2 * s / (den * den), 1e-9 * q[2],
                   "c3 = printed q_Fzr3");
        CHECK_NEAR(q[1], K_T * (K_T * p.q_fz2 + q[0] * p.q_fz2) * s / (den * den),
                   1e-9 * q[1], "c2 = k_t (k_t q_Fz2 + q_Fzr1 q_Fz2) s / (k_t - q_Fz1 s)^2");
        double prev = 0.0;
        for (int j = 0; j < 4; j++) {
            double rho = 4e-3 / pow(2.0, j);
            double f = ((q[2] * rho + q[1]) * rho + q[0]) * rho;
            double rho_tot = rho + f / K_T;
            double f_total = a * rho_tot + b * rho_tot * rho_tot;
            double mismatch = fabs(f - f_total);
            /* Fourth-order remainder: relative mismatch O(rho^3), about 1e-4 at 4 mm. */
            CHECK(mismatch <= 1e-3 * f, "omega %g rho %g: mismatch %g N of %g N",
                  omegas[o], rho, mismatch, f);
            if (j > 0) {
                double ratio = prev / mismatch;
                CHECK(ratio > 13.0 && ratio < 19.0,
                      "omega %g: halving rho divides the mismatch by %g (expect 16: O(rho^4))",
                      omegas[o], ratio);
            }
            prev = mismatch;
        }
    }
}

/* F_tz is continuous in z_t, never negative, and 0 when the ring is clear. */
static void sweep_continuity(const struct tire_model *m, const struct ives_road_window *road,
                             double x, double zdot, double v, double omega, double slope_max,
                             const char *what)
{
    struct tire_params p;
    double q[3];
    p = ives_test_defaults()->tire;
    tire_rrm_coefficients(&p, K_T, omega, q);
    double rho0 = tire_static_deflection(m);
    double z_lo = -0.006, z_hi = rho0 + p.q_v1 * omega * omega + 0.012;
    double h = 2e-7;
    int steps = (int)((z_hi - z_lo) / h);
    double rho_max = rho0 - z_lo + 0.02 + p.q_v1 * omega * omega;
    double alpha_c = asin(p.sigma_c_m / R_T);
    double gdot_max = (fabs(zdot) + slope_max * fabs(v)) / cos(alpha_c);
    double k_bound = q[0] + 2.0 * q[1] * rho_max + 3.0 * q[2] * rho_max * rho_max +
                     p.n_tr * (p.k_trd + p.c_trd * gdot_max / p.damping_ramp_m);
    double jump_tol = k_bound * h * 1.01 + 1e-9;
    double f_prev = force(m, road, x, z_lo, zdot, v, omega, NULL);
    double worst = 0.0;
    int negative = 0, jumps = 0;
    int seen[64] = {0};
    struct tire_force_parts parts;
    for (int i = 1; i <= steps; i++) {
        double z = z_lo + i * h;
        double f = force(m, road, x, z, zdot, v, omega, &parts);
        if (parts.elements_in_contact >= 0 && parts.elements_in_contact < 64)
            seen[parts.elements_in_contact] = 1;
        if (!(f >= 0.0))
            negative++;
        double d = fabs(f - f_prev);
        if (d > worst)
            worst = d;
        if (d > jump_tol)
            jumps++;
        f_prev = f;
    }
    int distinct = 0;
    for (int i = 0; i < 64; i++)
        distinct += seen[i];
    CHECK(negative == 0, "%s: %d negative forces", what, negative);
    CHECK(jumps == 0, "%s: %d jumps above %g N (worst %g N)", what, jumps, jump_tol, worst);
    CHECK(distinct >= p.n_tr / 2 + 1, "%s: sweep crossed %d distinct contact counts", what,
          distinct);
    CHECK(f_prev == 0.0, "%s: ring lifted clear gives F = %g", what, f_prev);
}

static void test_continuity_and_liftoff(void)
{
    struct tire_model *m = make_model(TIRE_FCT, 50.0);
    struct ives_road_window *flat = window_new(-1.0, 0.01, 201);
    struct ives_road_window *sine = window_new(0.0, 0.005, 1001);
    if (!m || !flat || !sine) {
        CHECK(0, "setup");
        goto out_free_model_and_windows;
    }
    const double amp = 0.004, lambda = 0.5;
    window_sine(sine, amp, lambda);
    double slope_max = amp * 2.0 * M_PI / lambda;
    sweep_continuity(m, flat, 0.0, 0.0, 15.0, 50.0, 0.0, "flat zdot 0");
    sweep_continuity(m, flat, 0.0, 0.3, 15.0, 50.0, 0.0, "flat zdot +0.3");
    sweep_continuity(m, flat, 0.0, -0.3, 15.0, 50.0, 0.0, "flat zdot -0.3");
    sweep_continuity(m, sine, 2.07, 0.05, 20.0, 50.0, slope_max, "sine v 20");

    /* Exactly zero force and derivatives once the ring is clear of the road. */
    struct tire_params p;
    p = ives_test_defaults()->tire;
    double clear = tire_static_deflection(m) + p.q_v1 * 50.0 * 50.0 + 1e-6;
    struct tire_contact_input in = {0.0, clear, -0.5, 15.0, 50.0};
    double f = -1.0, dz = -1.0, dzd = -1.0, zr = -1.0;
    struct ives_err err = {{0}, 0};
    CHECK(tire_vertical_force(m, &in, flat, &f, &dz, &dzd, &zr, &err) == 0, "%s", err.msg);
    CHECK(f == 0.0 && dz == 0.0 && dzd == 0.0, "clear: F %g dF/dz %g dF/dzdot %g", f, dz, dzd);
    CHECK(zr == 0.0, "flat road zr %g", zr);
    /* A ring rising fast with elements barely compressed: elements never pull. */
    struct tire_force_parts parts;
    force(m, flat, 0.0, tire_static_deflection(m) - 0.002, 5.0, 15.0, 50.0, &parts);
    CHECK(parts.fzp_n >= 0.0 && parts.elements_in_contact > 0,
          "fast rebound: F_tzp %g with %d elements in contact", parts.fzp_n,
          parts.elements_in_contact);
out_free_model_and_windows:
    tire_model_free(m);
    free(flat);
    free(sine);
}

/* The simplified spring is linear with slope q_Fzr1(0) up to lift-off. */
/* Eq. 12: the centrifugal growth q_V1 omega^2 moves the lift-off point and
 * adds to rho0 in the static balance at speed. */
static void test_rrm_speed(void)
{
    struct tire_params p;
    p = ives_test_defaults()->tire;
    struct ives_road_window *flat = window_new(-1.0, 0.01, 201);
    struct tire_model *m0 = make_model(TIRE_RRM, 0.0);
    const double omega = 110.0;
    struct tire_model *mw = make_model(TIRE_RRM, omega);
    if (!flat || !m0 || !mw) {
        CHECK(0, "setup");
        goto out_free_models_and_window;
    }
    double lift = tire_static_deflection(m0) + p.q_v1 * omega * omega;
    CHECK(force(m0, flat, 0.0, lift - 1e-7, 0.0, 0.0, omega, NULL) > 0.0,
          "still touching just below rho0 + q_V1 omega^2");
    CHECK(force(m0, flat, 0.0, lift + 1e-7, 0.0, 0.0, omega, NULL) == 0.0,
          "lifted off just above rho0 + q_V1 omega^2");
    /* Static balance at speed: the residual polynomial at omega carries W at
     * rho = rho0 + q_V1 omega^2. */
    double q[3], lo = 0.0, hi = 0.1;
    tire_rrm_coefficients(&p, K_T, omega, q);
    for (int it = 0; it < 200; it++) {
        double r = 0.5 * (lo + hi);
        if (((q[2] * r + q[1]) * r + q[0]) * r < STATIC_LOAD)
            lo = r;
        else
            hi = r;
    }
    CHECK_NEAR(tire_static_deflection(mw) + p.q_v1 * omega * omega, 0.5 * (lo + hi), 1e-12,
               "rho0 + q_V1 omega^2 carries the static load at speed");
out_free_models_and_window:
    free(flat);
    tire_model_free(m0);
    tire_model_free(mw);
}

/* The road moves under the patch at v: on an up-slope the elements are
 * compressed at the rate slope * v; a ring following the road sees none. */
static void test_frm_road_rate(void)
{
    struct tire_params p;
    p = ives_test_defaults()->tire;
    struct tire_model *m = make_model(TIRE_FCT, 0.0);
    struct ives_road_window *ramp = window_new(-1.0, 0.01, 201);
    if (!m || !ramp) {
        CHECK(0, "setup");
        goto out_free_model_and_window;
    }
    const double slope = 0.02, v = 15.0;
    for (int i = 0; i < ramp->count; i++)
        ramp->z_m[i] = slope * (ramp->x0_m + i * ramp->dx_m);
    struct tire_force_parts still, moving, follow;
    force(m, ramp, 0.0, 0.0, 0.0, 0.0, 0.0, &still);
    force(m, ramp, 0.0, 0.0, 0.0, v, 0.0, &moving);
    force(m, ramp, 0.0, 0.0, slope * v, v, 0.0, &follow);
    CHECK(still.elements_in_contact == p.n_tr, "all elements compressed at rest (%d)",
          still.elements_in_contact);
    double expect = p.n_tr * p.c_trd * slope * v;
    CHECK_NEAR(moving.fzp_n - still.fzp_n, expect, 1e-9 * expect,
               "up-slope at speed adds N c slope v of damping");
    CHECK_NEAR(follow.fzp_n, still.fzp_n, 1e-9 * still.fzp_n,
               "a ring following the road has no element rate");
out_free_model_and_window:
    tire_model_free(m);
    free(ramp);
}

static void test_spring_linear(void)
{
    struct tire_model *m = make_model(TIRE_SPRING, 0.0);
    struct ives_road_window *flat = window_new(-1.0, 0.01, 201);
    struct tire_params p;
    double q[3];
    p = ives_test_defaults()->tire;
    tire_rrm_coefficients(&p, K_T, 0.0, q);
    if (!m || !flat) {
        CHECK(0, "setup");
        goto out_free_model_and_window;
    }
    double rho0 = tire_static_deflection(m);
    const double omega = 120.0;  /* the spring ignores speed */
    for (int i = 0; i < 10; i++) {
        double z1 = -0.01 + i * 0.1 * rho0, z2 = z1 + 0.05 * rho0;
        double f1 = force(m, flat, 0.0, z1, 0.1, 20.0, omega, NULL);
        double f2 = force(m, flat, 0.0, z2, 0.1, 20.0, omega, NULL);
        double fm = force(m, flat, 0.0, 0.5 * (z1 + z2), 0.1, 20.0, omega, NULL);
        CHECK_NEAR((f2 - f1) / (z2 - z1), -q[0], 1e-7 * q[0], "spring slope");
        CHECK_NEAR(f1 + f2, 2.0 * fm, 1e-9 * STATIC_LOAD, "spring superposition");
    }
    struct tire_contact_input in = {0.0, 0.3 * rho0, 1.0, 20.0, omega};
    double f, dz, dzd;
    struct ives_err err = {{0}, 0};
    CHECK(tire_vertical_force(m, &in, flat, &f, &dz, &dzd, NULL, &err) == 0, "%s", err.msg);
    CHECK_NEAR(dz, -q[0], 1e-9 * q[0], "spring dF/dz");
    CHECK(dzd == 0.0, "spring has no damping: %g", dzd);
    CHECK(force(m, flat, 0.0, rho0, 0.0, 0.0, omega, NULL) == 0.0, "spring lift-off at rho0");
    CHECK(force(m, flat, 0.0, rho0 + 1e-4, 0.0, 0.0, omega, NULL) == 0.0, "spring clear");
    CHECK(force(m, flat, 0.0, rho0 - 1e-4, 0.0, 0.0, omega, NULL) > 0.0, "spring touching");
out_free_model_and_window:
    tire_model_free(m);
    free(flat);
}

/* A bump ahead and its mirror image behind give the same force (v = 0). */
static void test_frm_symmetric(void)
{
    struct tire_model *m = make_model(TIRE_FCT, 0.0);
    int n = 2001;
    struct ives_road_window *ahead = window_new(-1.0, 1e-3, n);
    struct ives_road_window *behind = window_new(-1.0, 1e-3, n);
    struct ives_road_window *flat = window_new(-1.0, 1e-3, n);
    if (!m || !ahead || !behind || !flat) {
        CHECK(0, "setup");
        goto out_free_model_and_windows;
    }
    for (int i = 0; i < n; i++) {
        double x = -1.0 + i * 1e-3;
        /* Reaches the outermost elements (d = +-sigma_c), where the printed
         * eq. 16 angles lose their symmetry. */
        double u = (x - 0.05) / 0.02;
        ahead->z_m[i] = fabs(u) < 1.0 ? 0.0025 * (1.0 + cos(M_PI * u)) : 0.0;
    }
    for (int i = 0; i < n; i++)
        behind->z_m[i] = ahead->z_m[n - 1 - i];
    const double zs[3] = {0.0, 0.004, -0.002};
    const double zdots[3] = {0.0, 0.05, -0.1};
    for (int k = 0; k < 3; k++) {
        struct tire_force_parts pa, pb, pf;
        force(m, ahead, 0.0, zs[k], zdots[k], 0.0, 0.0, &pa);
        force(m, behind, 0.0, zs[k], zdots[k], 0.0, 0.0, &pb);
        force(m, flat, 0.0, zs[k], zdots[k], 0.0, 0.0, &pf);
        CHECK(fabs(pa.fzp_n - pb.fzp_n) <= 1e-9 * pa.fzp_n,
              "z %g: F_tzp ahead %.12g vs behind %.12g", zs[k], pa.fzp_n, pb.fzp_n);
        CHECK(fabs(pa.dfzp_dz - pb.dfzp_dz) <= 1e-9 * fabs(pa.dfzp_dz), "dF_tzp/dz symmetric");
        CHECK(pa.fzp_n > pf.fzp_n + 20.0, "z %g: the bump loads the elements (%g vs flat %g)",
              zs[k], pa.fzp_n, pf.fzp_n);
        CHECK(pa.fzc_n == pf.fzc_n, "the RRM reads the road at the centre only");
    }
out_free_model_and_windows:
    tire_model_free(m);
    free(ahead);
    free(behind);
    free(flat);
}

/* Distance of every element's gamma to a kink (0, ramp) and of its radial
 * force to 0, from the documented geometry: guards the finite differences. */
static double kink_distance(const struct tire_model *m, const struct ives_road_window *road,
                            double x, double z, double zdot, double v)
{
    struct tire_params p;
    p = ives_test_defaults()->tire;
    double alpha_c = asin(p.sigma_c_m / R_T);
    double chord = sqrt(R_T * R_T - p.sigma_c_m * p.sigma_c_m);
    double ring = R_T - tire_static_deflection(m) + z;
    double dmin = INFINITY;
    for (int i = 0; i < p.n_tr; i++) {
        double a = -alpha_c + (2.0 * i + 1.0) * alpha_c / p.n_tr;
        double d = x + chord * tan(a), qd, sl;
        ives_road_window_elevation(road, d, &qd, NULL);
        ives_road_window_slope(road, d, &sl, NULL);
        double g = R_T - (ring - qd) / cos(a);
        double gd = -(zdot - sl * v) / cos(a);
        dmin = fmin(dmin, fmin(fabs(g), fabs(g - p.damping_ramp_m)));
        if (g > 0.0) {
            double radial = p.k_trd * g + p.c_trd * fmin(1.0, g / p.damping_ramp_m) * gd;
            dmin = fmin(dmin, fabs(radial) / (p.k_trd + p.c_trd * fabs(gd) / p.damping_ramp_m));
        }
    }
    return dmin;
}

/* Eq. 15-17 as documented, element by element, with the official window
 * readers: the model's F_tzp must match it everywhere in the window. */
static double frm_replica(const struct tire_model *m, const struct ives_road_window *road,
                          double x, double z, double zdot, double v)
{
    struct tire_params p;
    p = ives_test_defaults()->tire;
    double alpha_c = asin(p.sigma_c_m / R_T);
    double f = 0.0;
    for (int i = 0; i < p.n_tr; i++) {
        double a = -alpha_c + (2.0 * i + 1.0) * alpha_c / p.n_tr;
        double d = x + sqrt(R_T * R_T - p.sigma_c_m * p.sigma_c_m) * tan(a), qd, sl;
        ives_road_window_elevation(road, d, &qd, NULL);
        ives_road_window_slope(road, d, &sl, NULL);
        double g = R_T - (R_T - tire_static_deflection(m) + z - qd) / cos(a);
        double gd = -(zdot - sl * v) / cos(a);
        if (g > 0.0)
            f += fmax(0.0, p.k_trd * g + p.c_trd * fmin(1.0, g / p.damping_ramp_m) * gd) * cos(a);
    }
    return f;
}

static void test_frm_replica(void)
{
    struct tire_model *m = make_model(TIRE_FCT, 30.0);
    struct ives_road_window *road = window_new(0.0, 0.01, 101);
    if (!m || !road) {
        CHECK(0, "setup");
        goto out_free_model_and_window;
    }
    for (int i = 0; i < road->count; i++)
        road->z_m[i] = 0.004 * sin(0.9 * i) + 0.002 * cos(2.3 * i);
    /* Positions from the lowest to the highest admissible, grid points included. */
    double x_lo = 0.01 + 0.06, x_hi = 1.0 - 0.01 - 0.06;
    int bad = 0;
    for (int k = 0; k <= 400; k++) {
        double x = k % 50 == 0 ? 0.1 + 0.01 * (k / 50) : x_lo + (x_hi - x_lo) * k / 400.0;
        double z = 0.003 * sin(0.7 * k), zdot = 0.2 * cos(1.1 * k), v = 25.0;
        struct tire_force_parts parts;
        force(m, road, x, z, zdot, v, 30.0, &parts);
        double want = frm_replica(m, road, x, z, zdot, v);
        if (!(fabs(parts.fzp_n - want) <= 1e-9 * (1.0 + want)))
            bad++;
    }
    CHECK(bad == 0, "%d of 401 states differ from the documented eq. 15-17", bad);
    struct tire_contact_input in = {x_hi + 0.006, 0.0, 0.0, 25.0, 30.0};
    struct ives_err err = {{0}, 0};
    double f;
    CHECK(tire_vertical_force(m, &in, road, &f, NULL, NULL, NULL, &err) < 0 &&
          strstr(err.msg, "road slope") != NULL, "slope beyond the window rejected: %s",
          err.msg);
out_free_model_and_window:
    tire_model_free(m);
    free(road);
}

static void check_derivatives(const struct tire_model *m, const struct ives_road_window *road,
                              double x, double z, double zdot, double v, double omega,
                              const char *what)
{
    double hz = 1e-8, hzd = 1e-5;
    CHECK(kink_distance(m, road, x, z, zdot, v) > 1e3 * hz, "%s: state away from kinks", what);
    struct tire_contact_input in = {x, z, zdot, v, omega};
    double f, dz, dzd;
    struct ives_err err = {{0}, 0};
    CHECK(tire_vertical_force(m, &in, road, &f, &dz, &dzd, NULL, &err) == 0, "%s", err.msg);
    double fd_z = (force(m, road, x, z + hz, zdot, v, omega, NULL) -
                   force(m, road, x, z - hz, zdot, v, omega, NULL)) / (2.0 * hz);
    double fd_zd = (force(m, road, x, z, zdot + hzd, v, omega, NULL) -
                    force(m, road, x, z, zdot - hzd, v, omega, NULL)) / (2.0 * hzd);
    CHECK(fabs(dz - fd_z) <= 1e-5 * fabs(dz) + 1e-3, "%s: dF/dz %.10g vs FD %.10g", what, dz,
          fd_z);
    CHECK(fabs(dzd - fd_zd) <= 1e-6 * fabs(dzd) + 1e-6, "%s: dF/dzdot %.10g vs FD %.10g",
          what, dzd, fd_zd);
    CHECK(dz < 0.0, "%s: the force falls as the ring rises (%g)", what, dz);
}

static void test_derivatives(void)
{
    struct tire_model *fct = make_model(TIRE_FCT, 80.0);
    struct tire_model *rrm = make_model(TIRE_RRM, 80.0);
    struct ives_road_window *flat = window_new(-1.0, 0.01, 201);
    struct ives_road_window *sine = window_new(0.0, 0.005, 1001);
    if (!fct || !rrm || !flat || !sine) {
        CHECK(0, "setup");
        goto out_free_models_and_windows;
    }
    window_sine(sine, 0.003, 0.7);
    check_derivatives(fct, sine, 1.33, 0.0, 0.03, 20.0, 80.0, "fct sine");
    check_derivatives(fct, sine, 2.61, -0.004, -0.2, 20.0, 80.0, "fct sine compressed");
    check_derivatives(rrm, sine, 1.33, 0.002, 0.03, 20.0, 80.0, "rrm sine");

    /* Edge elements inside the damping ramp, compressing. */
    struct tire_params p;
    p = ives_test_defaults()->tire;
    double alpha0 = -asin(p.sigma_c_m / R_T) * (1.0 - 1.0 / p.n_tr);
    double rho0 = tire_static_deflection(fct);
    double z_ramp = rho0 - R_T + (R_T - 0.5 * p.damping_ramp_m) * cos(alpha0);
    check_derivatives(fct, flat, 0.0, z_ramp, -0.05, 0.0, 80.0, "fct edge in ramp");
    struct tire_force_parts parts;
    force(fct, flat, 0.0, z_ramp, -0.05, 0.0, 80.0, &parts);
    /* In the ramp an element's damping is c gamma/ramp: edges at half ramp. */
    double alpha_in = -asin(p.sigma_c_m / R_T) * (1.0 - 3.0 / p.n_tr);
    double g_in = R_T - (R_T - rho0 + z_ramp) / cos(alpha_in);
    double expect_c = 2.0 * p.c_trd * 0.5 + (p.n_tr - 2) * p.c_trd;
    CHECK(g_in > p.damping_ramp_m, "second element beyond the ramp (%g)", g_in);
    CHECK_NEAR(-parts.dfzp_dzdot, expect_c, 1e-9 * expect_c, "damping with edges half faded");
out_free_models_and_windows:
    tire_model_free(fct);
    tire_model_free(rrm);
    free(flat);
    free(sine);
}

static void test_magic_formula(void)
{
    struct tire_params p;
    p = ives_test_defaults()->tire;
    double dmu;
    CHECK(tire_mf_mu(&p, 0.0, &dmu) == 0.0, "mu(0) = 0");
    CHECK(dmu > 0.0, "mu rises through 0");
    /* Slope at zero slip is B C D. */
    CHECK_NEAR(dmu, p.mf_b * p.mf_c * p.mf_d, 1e-12, "dmu/dk(0) = BCD");
    for (int i = 1; i <= 20; i++) {
        double k = 0.037 * i;
        CHECK(tire_mf_mu(&p, -k, NULL) == -tire_mf_mu(&p, k, NULL), "mu odd at %g", k);
        double an;
        tire_mf_mu(&p, k, &an);
        double h = 1e-6;
        double fd = (tire_mf_mu(&p, k + h, NULL) - tire_mf_mu(&p, k - h, NULL)) / (2.0 * h);
        CHECK(fabs(an - fd) <= 1e-6 * (1.0 + fabs(an)), "dmu/dk at %g: %g vs %g", k, an, fd);
    }
    /* Peak D where C atan(phi) = pi/2: solve phi(u) = tan(pi/(2C)), u = B k. */
    double target = tan(M_PI / (2.0 * p.mf_c)), lo = 0.0, hi = 100.0;
    for (int it = 0; it < 200; it++) {
        double u = 0.5 * (lo + hi);
        double phi = u - p.mf_e * (u - atan(u));
        if (phi < target)
            lo = u;
        else
            hi = u;
    }
    double k_peak = 0.5 * (lo + hi) / p.mf_b;
    double best = -1.0, k_best = 0.0;
    for (int i = 0; i <= 10000; i++) {
        double k = 1e-4 * i;
        double mu = tire_mf_mu(&p, k, NULL);
        if (mu > best) {
            best = mu;
            k_best = k;
        }
    }
    CHECK_NEAR(best, p.mf_d, 1e-6, "peak mu = D");
    CHECK_NEAR(k_best, k_peak, 2e-3, "slip at the peak");
    CHECK(k_peak > 0.1 && k_peak < 0.25, "peak slip %g in the dry-road range", k_peak);

    struct tire_model *m = make_model(TIRE_SPRING, 0.0);
    if (m) {
        CHECK_NEAR(tire_slip(m, 20.0 / R_T, 20.0), 0.0, 1e-15, "free rolling slip");
        CHECK_NEAR(tire_slip(m, 22.0 / R_T, 20.0), 0.1, 1e-12, "10% drive slip");
        CHECK_NEAR(tire_slip(m, 1.0, 0.0), R_T / 0.1, 1e-12, "standstill slip held finite");
    }
    tire_model_free(m);
}

/* The block predicts the contact along the road at the forward speed. */
static void test_block(void)
{
    struct tire_model *m = make_model(TIRE_FCT, 20.0 / R_T);
    struct ives_road_window *road = window_new(0.0, 0.01, 1001);
    struct ives_tire_block *blk = calloc(1, sizeof *blk);
    if (!m || !road || !blk) {
        CHECK(0, "setup");
        goto out_free_model_window_block;
    }
    const double amp = 0.01, lambda = 2.0;
    window_sine(road, amp, lambda);
    struct ives_plant_state ref;
    memset(&ref, 0, sizeof ref);
    ref.t_ns = 5000000;
    ref.x_m = 3.0;
    ref.v_mps = 20.0;
    ref.omega_radps = 1.05 * 20.0 / R_T;
    ref.z_t_m = 0.001;
    ref.zdot_t_mps = 0.05;
    int64_t t_start = 6000000;
    double dt = 1e-4;
    int count = 11;
    struct ives_err err = {{0}, 0};
    CHECK(tire_compute_block(m, &ref, road, t_start, dt, count, blk, &err) == 0, "%s", err.msg);
    CHECK(blk->t_ns == t_start && blk->dt_s == dt && blk->count == count, "block header");
    double zr_min = INFINITY, zr_max = -INFINITY;
    double interp_err = amp * pow(2.0 * M_PI / lambda, 2) * 0.01 * 0.01 / 8.0;
    for (int j = 0; j < count; j++) {
        double tau = 1e-3 + j * dt;
        double x = ref.x_m + ref.v_mps * tau;
        double z = ref.z_t_m + ref.zdot_t_mps * tau;
        CHECK(fabs(blk->zr_m[j] - amp * sin(2.0 * M_PI * x / lambda)) <= interp_err * 1.01 + 1e-15,
              "sample %d: zr %g vs road %g at x %g", j, blk->zr_m[j],
              amp * sin(2.0 * M_PI * x / lambda), x);
        zr_min = fmin(zr_min, blk->zr_m[j]);
        zr_max = fmax(zr_max, blk->zr_m[j]);
        CHECK_NEAR(blk->z_ref_m[j], z, 1e-15, "predicted z_t");
        CHECK(blk->zdot_ref_mps[j] == ref.zdot_t_mps, "reference zdot");
        struct tire_contact_input in = {x, z, ref.zdot_t_mps, ref.v_mps, ref.omega_radps};
        double f = NAN, dz = NAN, dzd = NAN;
        CHECK(tire_vertical_force(m, &in, road, &f, &dz, &dzd, NULL, &err) == 0, "sample %d: %s",
              j, err.msg);
        CHECK_NEAR(blk->fz_n[j], f, 1e-9 * f, "block force = force at the predicted state");
        CHECK_NEAR(blk->dfz_dz[j], dz, 1e-9 * fabs(dz), "block dF/dz");
        CHECK_NEAR(blk->dfz_dzdot[j], dzd, 1e-9 * fabs(dzd), "block dF/dzdot");
    }
    /* 22 mm of travel on a 2 m sine near its crest-to-zero slope: a visible change. */
    CHECK(zr_max - zr_min > 5e-4, "the block follows the road (range %g m)", zr_max - zr_min);

    double k = tire_slip(m, ref.omega_radps, ref.v_mps);
    struct tire_params p;
    p = ives_test_defaults()->tire;
    CHECK_NEAR(blk->mu_x, tire_mf_mu(&p, k, NULL), 1e-15, "mu_x at the reference slip");
    double hw = 1e-4, hv = 1e-5;
    double fd_w = (tire_mf_mu(&p, tire_slip(m, ref.omega_radps + hw, ref.v_mps), NULL) -
                   tire_mf_mu(&p, tire_slip(m, ref.omega_radps - hw, ref.v_mps), NULL)) / (2 * hw);
    double fd_v = (tire_mf_mu(&p, tire_slip(m, ref.omega_radps, ref.v_mps + hv), NULL) -
                   tire_mf_mu(&p, tire_slip(m, ref.omega_radps, ref.v_mps - hv), NULL)) / (2 * hv);
    CHECK(fabs(blk->dmu_domega - fd_w) <= 1e-6 * fabs(fd_w), "dmu/domega %g vs %g",
          blk->dmu_domega, fd_w);
    CHECK(fabs(blk->dmu_dv - fd_v) <= 1e-6 * fabs(fd_v), "dmu/dv %g vs %g", blk->dmu_dv, fd_v);
    CHECK(blk->omega_ref == ref.omega_radps && blk->v_ref == ref.v_mps, "reference speeds");

    /* Reversing: the slip derivative in v keeps its sign convention. */
    ref.v_mps = -3.0;
    ref.omega_radps = -1.1 * 3.0 / R_T;
    CHECK(tire_compute_block(m, &ref, road, t_start, dt, count, blk, &err) == 0, "%s", err.msg);
    fd_v = (tire_mf_mu(&p, tire_slip(m, ref.omega_radps, ref.v_mps + hv), NULL) -
            tire_mf_mu(&p, tire_slip(m, ref.omega_radps, ref.v_mps - hv), NULL)) / (2 * hv);
    CHECK(fabs(blk->dmu_dv - fd_v) <= 1e-6 * fabs(fd_v), "reverse dmu/dv %g vs %g",
          blk->dmu_dv, fd_v);

    /* Errors: too many samples, and a prediction that leaves the window. */
    ref.v_mps = 20.0;
    ref.omega_radps = 20.0 / R_T;
    CHECK(tire_compute_block(m, &ref, road, t_start, dt, IVES_BLOCK_MAX + 1, blk, &err) < 0,
          "count above IVES_BLOCK_MAX rejected");
    ref.x_m = 9.9;
    err.msg[0] = '\0';
    CHECK(tire_compute_block(m, &ref, road, t_start, dt, count, blk, &err) < 0,
          "road beyond the window rejected");
    CHECK(strncmp(err.msg, "tire: ", 6) == 0 && strstr(err.msg, "outside the road window"),
          "window error propagated: '%s'", err.msg);
out_free_model_window_block:
    tire_model_free(m);
    free(road);
    free(blk);
}

static void test_errors(void)
{
    struct tire_params p;
    struct tire_model *m = NULL;
    struct ives_err err = {{0}, 0};
    p = ives_test_defaults()->tire;
    CHECK(tire_model_create(&m, &p, 1.0e5, R_T, STATIC_LOAD, 0.0, &err) < 0 && !m,
          "k_t below q_Fz1 rejected");
    CHECK(strstr(err.msg, "k_t") != NULL, "message names k_t: %s", err.msg);
    /* q_Fz1 (1 + q_V2 omega) reaches k_t at omega = (k_t/q_Fz1 - 1)/q_V2 ~ 13 000 rad/s. */
    CHECK(tire_model_create(&m, &p, K_T, R_T, STATIC_LOAD, 14000.0, &err) < 0,
          "omega0 beyond the eq. 14 singularity rejected");
    CHECK(tire_model_create(&m, &p, K_T, R_T, NAN, 0.0, &err) < 0, "NaN static load rejected");
    CHECK(tire_model_create(&m, &p, K_T, R_T, 1e9, 0.0, &err) < 0, "absurd load rejected");
    p.n_tr = 0;
    CHECK(tire_model_create(&m, &p, K_T, R_T, STATIC_LOAD, 0.0, &err) < 0, "n_tr 0 rejected");
    p = ives_test_defaults()->tire;
    p.sigma_c_m = 0.4;
    CHECK(tire_model_create(&m, &p, K_T, R_T, STATIC_LOAD, 0.0, &err) < 0,
          "sigma_c beyond R_t rejected");
    p = ives_test_defaults()->tire;
    CHECK(tire_model_create(&m, &p, K_T, R_T, STATIC_LOAD, 0.0, &err) == 0, "%s", err.msg);
    struct ives_road_window *flat = window_new(-1.0, 0.01, 201);
    if (m && flat) {
        struct tire_contact_input in = {0.0, NAN, 0.0, 0.0, 0.0};
        double f;
        CHECK(tire_vertical_force(m, &in, flat, &f, NULL, NULL, NULL, &err) < 0,
              "NaN z_t rejected");
        in.z_t_m = 0.0;
        in.omega_radps = 2e4;
        CHECK(tire_vertical_force(m, &in, flat, &f, NULL, NULL, NULL, &err) < 0,
              "omega beyond the eq. 14 singularity rejected");
        in.omega_radps = 0.0;
        in.x_m = 5.0;
        CHECK(tire_vertical_force(m, &in, flat, &f, NULL, NULL, NULL, &err) < 0 &&
              strncmp(err.msg, "tire: ", 6) == 0, "outside window: %s", err.msg);
    }
    tire_model_free(m);
    free(flat);
}

int main(void)
{
    test_static_equilibrium();
    test_rrm_series_inversion();
    test_continuity_and_liftoff();
    test_rrm_speed();
    test_frm_road_rate();
    test_spring_linear();
    test_frm_symmetric();
    test_frm_replica();
    test_derivatives();
    test_magic_formula();
    test_block();
    test_errors();
    return ives_test_finish("test_tire");
}
