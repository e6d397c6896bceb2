/*
 * test_srm: checks of the SRM model (services/srm/srm_model.c, paper eqs.
 * 1-9) that fail if the physics is wrong: the inductance profile (eq. 1-2),
 * the flux linkage and its printed form (eq. 3), the torque from co-energy
 * and its printed form (eq. 6-7), the overlap and radial force (eq. 8), the
 * vertical UEMF (eq. 9) and its stiffness, the current chopping, the speed
 * loop anti-windup, and the block sampling (contiguity, centred averages).
 * Units: H, A, Wb, N*m, rad, m, N, s.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ives_scenario.h"
#include "ives_test.h"
#include "srm_model.h"

#define DEG (M_PI / 180.0)

static struct ives_srm_block blk_a, blk_b;

/* La(i), Lm(i) and their first and second integrals from the params */
static double poly(const double *a, double i)
{
    return a[0] + i * (a[1] + i * (a[2] + i * a[3]));
}

static double poly_int(const double *a, double i)
{
    double s = 0.0;
    for (int n = 0; n < SRM_NPOLY; n++)
        s += a[n] * pow(i, n + 1) / (n + 1);
    return s;
}

static double poly_int2(const double *a, double i)
{
    double s = 0.0;
    for (int n = 0; n < SRM_NPOLY; n++)
        s += a[n] * pow(i, n + 2) / ((n + 1) * (n + 2));
    return s;
}

/* Co-energy W'(theta, i) = int_0^i psi di' by composite Simpson (independent
 * of the analytic M_j used by the model). */
static double coenergy_numeric(const struct srm_params *p, double theta, double i)
{
    const int n = 400;
    double h = i / n, s = srm_flux(p, theta, 0.0) + srm_flux(p, theta, i);
    for (int k = 1; k < n; k++)
        s += (k % 2 ? 4.0 : 2.0) * srm_flux(p, theta, k * h);
    return s * h / 3.0;
}

static void test_inductance_profile(const struct srm_params *p)
{
    const double currents[] = { 0.0, 5.0, 12.0, 23.0, 40.0 };
    for (size_t k = 0; k < sizeof currents / sizeof currents[0]; k++) {
        double i = currents[k];
        double la = poly(p->la_coef, i), lm = poly(p->lm_coef, i);
        CHECK_NEAR(srm_inductance(p, 0.0, i), p->lu_h, 1e-12, "L(0 deg) = Lu");
        CHECK_NEAR(srm_inductance(p, 15.0 * DEG, i), lm, 1e-12, "L(15 deg) = Lm");
        CHECK_NEAR(srm_inductance(p, 30.0 * DEG, i), la, 1e-12, "L(30 deg) = La");
        CHECK_NEAR(srm_inductance(p, 60.0 * DEG, i), p->lu_h, 1e-12, "L(60 deg) = Lu");
        /* symmetric about alignment */
        CHECK_NEAR(srm_inductance(p, 20.0 * DEG, i), srm_inductance(p, 40.0 * DEG, i), 1e-12,
                   "L symmetric about 30 deg");
    }
}

static void test_flux(const struct srm_params *p)
{
    const double thetas[] = { 0.0, 3.0, 10.0, 15.0, 22.0, 30.0, 41.0 };
    const double currents[] = { 1.0, 8.0, 17.0, 23.0, 35.0 };
    for (size_t a = 0; a < sizeof thetas / sizeof thetas[0]; a++) {
        double th = thetas[a] * DEG;
        double x = SRM_NR * th;
        for (size_t b = 0; b < sizeof currents / sizeof currents[0]; b++) {
            double i = currents[b];
            /* L is the incremental inductance: dpsi/di = L (eq. 3 vs eq. 1) */
            double di = 1e-4;
            double dpsi_di = (srm_flux(p, th, i + di) - srm_flux(p, th, i - di)) / (2 * di);
            CHECK_NEAR(dpsi_di, srm_inductance(p, th, i), 1e-8, "dpsi/di = L");
            /* dpsi/dtheta against a central difference */
            double dth = 1e-6;
            double fd = (srm_flux(p, th + dth, i) - srm_flux(p, th - dth, i)) / (2 * dth);
            CHECK_NEAR(srm_dflux_dtheta(p, th, i), fd, 1e-6 * (1.0 + fabs(fd)), "dpsi/dtheta vs FD");
            /* eq. 3 as printed (c_n = a_{n-1}/n, d_n = b_{n-1}/n) is the same function */
            double printed = 0.5 * (cos(x) * cos(x) - cos(x)) * poly_int(p->la_coef, i)
                             + sin(x) * sin(x) * poly_int(p->lm_coef, i)
                             + 0.5 * p->lu_h * i * (cos(x) * cos(x) + cos(x));
            CHECK_NEAR(srm_flux(p, th, i), printed, 1e-12, "eq. 3 printed form");
        }
    }
    CHECK_NEAR(srm_flux(p, 30.0 * DEG, 23.0), poly_int(p->la_coef, 23.0), 1e-12, "psi aligned");
    CHECK_NEAR(srm_flux(p, 0.0, 23.0), p->lu_h * 23.0, 1e-12, "psi unaligned");
}

static void test_torque(const struct srm_params *p)
{
    const double currents[] = { 2.0, 10.0, 23.0, 40.0 };
    for (size_t b = 0; b < sizeof currents / sizeof currents[0]; b++) {
        double i = currents[b];
        CHECK_NEAR(srm_phase_torque(p, 0.0, i), 0.0, 1e-12, "T at unaligned");
        CHECK_NEAR(srm_phase_torque(p, 30.0 * DEG, i), 0.0, 1e-10, "T at aligned");
        CHECK_NEAR(srm_phase_torque(p, 60.0 * DEG, i), 0.0, 1e-10, "T at next unaligned");
        /* motoring between unaligned and aligned, generating after */
        CHECK(srm_phase_torque(p, 10.0 * DEG, i) > 0.0, "T(10 deg, %g A) > 0", i);
        CHECK(srm_phase_torque(p, 25.0 * DEG, i) > 0.0, "T(25 deg, %g A) > 0", i);
        CHECK(srm_phase_torque(p, 40.0 * DEG, i) < 0.0, "T(40 deg, %g A) < 0", i);
        CHECK_NEAR(srm_phase_torque(p, 40.0 * DEG, i), -srm_phase_torque(p, 20.0 * DEG, i),
                   1e-9, "T odd about alignment");
        for (double deg = 2.0; deg < 60.0; deg += 7.0) {
            double th = deg * DEG, dth = 1e-5;
            double fd = (coenergy_numeric(p, th + dth, i) - coenergy_numeric(p, th - dth, i))
                        / (2 * dth);
            CHECK_NEAR(srm_phase_torque(p, th, i), fd, 1e-5 * (1.0 + fabs(fd)),
                       "T = dW'/dtheta (numeric co-energy)");
            /* eq. 7 as printed (with i^{nk} read as i^n) */
            double x = SRM_NR * th, c[6] = { 0 }, d[6] = { 0 }, e[6] = { 0 }, f[6] = { 0 };
            for (int n = 1; n <= SRM_NPOLY; n++) {
                c[n] = p->la_coef[n - 1] / n;
                d[n] = p->lm_coef[n - 1] / n;
            }
            for (int n = 2; n <= SRM_NPOLY; n++) {
                e[n] = 0.5 * SRM_NR * c[n];
                f[n] = SRM_NR * d[n] - e[n];
            }
            e[1] = 0.5 * SRM_NR * (c[1] - p->lu_h);
            f[1] = 0.5 * SRM_NR * (2.0 * d[1] - c[1] - p->lu_h);
            double printed = 0.0;
            for (int n = 1; n <= SRM_NPOLY + 1; n++)
                printed += sin(x) * e[n - 1] * pow(i, n) / n + sin(2 * x) * f[n - 1] * pow(i, n) / n;
            CHECK_NEAR(srm_phase_torque(p, th, i), printed, 1e-9 * (1.0 + fabs(printed)),
                       "eq. 7 printed form");
        }
        /* at constant current the torque is conservative over a pole pitch,
         * and from unaligned to aligned it converts W'_a - W'_u */
        const int n = 600;
        double s = 0.0, s_half = 0.0;
        for (int k = 0; k < n; k++) {
            double t = srm_phase_torque(p, (k + 0.5) * (60.0 * DEG) / n, i);
            s += t;
            if (k < n / 2)
                s_half += t;
        }
        s *= (60.0 * DEG) / n;
        s_half *= (60.0 * DEG) / n;
        CHECK_NEAR(s, 0.0, 1e-9, "int T dtheta over 60 deg");
        double dw = poly_int2(p->la_coef, i) - 0.5 * p->lu_h * i * i;
        CHECK_NEAR(s_half, dw, 1e-4 * dw, "int_0^30 T dtheta = W'_a - W'_u");
    }
}

static void test_overlap_radial(const struct srm_params *p)
{
    double half = 0.5 * (p->pole_arc_stator_deg + p->pole_arc_rotor_deg);
    double maxo = fmin(p->pole_arc_stator_deg, p->pole_arc_rotor_deg);
    CHECK_NEAR(srm_overlap(p, 0.0), 0.0, 1e-15, "delta unaligned");
    CHECK_NEAR(srm_overlap(p, (30.0 - half + 0.5) * DEG), 0.5 * DEG, 1e-12, "delta at first contact + 0.5 deg");
    CHECK_NEAR(srm_overlap(p, (30.0 - half - 0.5) * DEG), 0.0, 1e-15, "delta before first contact");
    CHECK_NEAR(srm_overlap(p, 30.0 * DEG), maxo * DEG, 1e-12, "delta aligned = smaller arc");
    CHECK_NEAR(srm_overlap(p, 20.0 * DEG), (half - 10.0) * DEG, 1e-12, "delta at 20 deg");
    CHECK_NEAR(srm_overlap(p, 40.0 * DEG), srm_overlap(p, 20.0 * DEG), 1e-12, "delta symmetric");
    double th = 25.0 * DEG, i = 20.0;
    double fr = srm_radial_force(p, th, i);
    CHECK(fr < 0.0, "F_r attractive (%g N)", fr);
    CHECK_NEAR(fr, -srm_phase_torque(p, th, i) * srm_overlap(p, th) / p->air_gap_m, 1e-9, "eq. 8");
    /* after alignment T < 0 but the pull stays attractive */
    CHECK(srm_radial_force(p, 35.0 * DEG, i) < 0.0, "F_r attractive past alignment");
}

static void test_uemf(const struct srm_params *p)
{
    struct ives_err err;
    const double n[IVES_NPHASE] = { 3.0, 7.0, 5.0, 2.0 };
    double lg = p->air_gap_m, fu, dfu, fu2, dfu2;
    CHECK(ives_uemf_vertical(n, 0.0, lg, &fu, &dfu, &err) == 0, "uemf at 0");
    CHECK_NEAR(fu, 0.0, 1e-12, "F_u(0) = 0");
    double expect_k0 = 0.0;
    for (int k = 0; k < IVES_NPHASE; k++)
        expect_k0 += -2.0 * n[k] * pow(cos(srm_beta(k)), 2) / (lg * lg);
    CHECK_NEAR(dfu, expect_k0, 1e-9 * fabs(expect_k0), "dF_u/deps(0) = -2 sum N cos^2 b / lg^2");
    const double eps_list[] = { 1e-5, 1e-4, 3e-4, 6e-4 };
    for (size_t a = 0; a < sizeof eps_list / sizeof eps_list[0]; a++) {
        double e = eps_list[a];
        CHECK(ives_uemf_vertical(n, e, lg, &fu, &dfu, &err) == 0, "uemf +eps: %s", err.msg);
        CHECK(ives_uemf_vertical(n, -e, lg, &fu2, &dfu2, &err) == 0, "uemf -eps: %s", err.msg);
        CHECK(fu < 0.0, "F_u(%g) < 0 (stator pulled towards the closing gap): %g", e, fu);
        CHECK_NEAR(fu2, -fu, 1e-9 * fabs(fu), "F_u odd");
        CHECK_NEAR(dfu2, dfu, 1e-9 * fabs(dfu), "dF_u/deps even");
        CHECK(dfu < 0.0, "negative stiffness");
        double h = 1e-9, fp, fm;
        ives_uemf_vertical(n, e + h, lg, &fp, NULL, &err);
        ives_uemf_vertical(n, e - h, lg, &fm, NULL, &err);
        CHECK_NEAR(dfu, (fp - fm) / (2 * h), 1e-5 * fabs(dfu), "dF_u/deps vs FD");
    }
    /* phase at beta = 90 deg (index 2) does not act vertically */
    const double only2[IVES_NPHASE] = { 0.0, 0.0, 9.0, 0.0 };
    ives_uemf_vertical(only2, 3e-4, lg, &fu, &dfu, &err);
    CHECK(fu == 0.0 && dfu == 0.0, "beta = 90 deg: no vertical force (%g, %g)", fu, dfu);
    /* one phase at beta = 0: exact eq. 9 */
    const double only0[IVES_NPHASE] = { 4.0, 0.0, 0.0, 0.0 };
    ives_uemf_vertical(only0, 2e-4, lg, &fu, NULL, &err);
    CHECK_NEAR(fu, -4.0 / (lg - 2e-4) + 4.0 / (lg + 2e-4), 1e-9, "eq. 9 single phase");
    /* gap closed */
    CHECK(ives_uemf_vertical(n, 0.96 * lg, lg, &fu, &dfu, &err) < 0 && strstr(err.msg, "gap closed"),
          "gap closed error: %s", err.msg);
    CHECK(ives_uemf_vertical(n, NAN, lg, &fu, &dfu, &err) < 0, "NaN eps rejected");
    const double bad[IVES_NPHASE] = { 1.0, INFINITY, 0.0, 0.0 };
    CHECK(ives_uemf_vertical(bad, 0.0, lg, &fu, &dfu, &err) < 0, "Inf N rejected");
    /* the gap check ignores phases without force */
    const double none0[IVES_NPHASE] = { 0.0, 0.0, 1.0, 0.0 };
    CHECK(ives_uemf_vertical(none0, 0.99 * lg, lg, &fu, &dfu, &err) == 0, "gap check only for N != 0");
}

static void test_phase_angles(void)
{
    for (int k = 0; k < IVES_NPHASE; k++) {
        CHECK_NEAR(srm_phase_angle(k * 15.0 * DEG, k), 0.0, 1e-12, "phase k unaligned at k*15 deg");
        CHECK_NEAR(srm_phase_angle(k * 15.0 * DEG + 30.0 * DEG, k), 30.0 * DEG, 1e-12, "aligned");
        CHECK_NEAR(srm_beta(k), k * 45.0 * DEG, 1e-15, "beta_k");
        for (double th = -7.0; th < 7.0; th += 0.37) {
            double a = srm_phase_angle(th, k);
            CHECK(a >= 0.0 && a < M_PI / 3.0, "phase angle in [0, 60 deg): %g", a);
        }
    }
    CHECK(isnan(srm_phase_angle(0.0, 4)), "bad phase index");
}

static void test_params(void)
{
    struct srm_params p;
    struct ives_err err;
    p = ives_test_defaults()->srm;
    CHECK(srm_params_validate(&p, &err) == 0, "defaults valid: %s", err.msg);
    /* each case spoils one field; the message must name it */
    const char *keys[] = { "srm.lu_h", "srm.theta_on_deg", "srm.la1", "inductance",
                           "srm.air_gap_m", "srm.dt_us" };
    for (size_t c = 0; c < sizeof keys / sizeof keys[0]; c++) {
        p = ives_test_defaults()->srm;
        switch (c) {
        case 0: p.lu_h = -0.006; break;
        case 1: p.theta_on_deg = 29.0; break;
        case 2: p.la_coef[1] = NAN; break;
        case 3: p.la_coef[0] = -0.1; break;
        case 4: p.air_gap_m = 0.0; break;
        default: p.dt_us = INFINITY; break;
        }
        err.msg[0] = '\0';
        int rc = srm_params_validate(&p, &err);
        CHECK(rc < 0 && strstr(err.msg, keys[c]), "case %zu names %s: '%s'", c, keys[c], err.msg);
        struct srm_model *m = NULL;
        CHECK(srm_model_create(&m, &p, 40.0, 0, &err) < 0 && m == NULL, "create rejects case %zu", c);
    }
}

/* Drive at 126.6 rad/s with v far below v_set: the speed loop saturates at
 * i_max, the chopper must hold the current within the band. */
static void test_chopping(const struct srm_params *p)
{
    struct srm_model *m = NULL;
    struct ives_err err;
    double omega = 40.0 / 0.316;
    CHECK(srm_model_create(&m, p, 40.0, 0, &err) == 0, "create: %s", err.msg);
    if (!m)
        return;
    double min_i = 0.0, max_i = 0.0, min_n = 0.0, max_n = 0.0;
    int ok = 1;
    for (int b = 0; b < 200 && ok; b++) {
        ok = srm_step(m, omega, 0.0, b * 1000000LL, (b + 1) * 1000000LL, 1e-4, &blk_a, &err) == 0;
        for (int j = 0; j < blk_a.count; j++) {
            for (int k = 0; k < IVES_NPHASE; k++) {
                min_n = fmin(min_n, blk_a.radial_nm[j][k]);
                max_n = fmax(max_n, blk_a.radial_nm[j][k]);
            }
        }
        for (int k = 0; k < IVES_NPHASE; k++) {
            double i = srm_phase_current(m, k);
            min_i = fmin(min_i, i);
            max_i = fmax(max_i, i);
        }
    }
    CHECK(ok, "srm_step: %s", err.msg);
    CHECK_NEAR(blk_a.i_ref_a, p->i_max_a, 0.0, "i_ref saturated at i_max");
    CHECK(srm_peak_current(m) <= p->i_max_a + p->i_band_a, "peak %g A <= i_max + band",
          srm_peak_current(m));
    /* the thresholds are located within the step, so the overshoot is far
     * below the one-step bound */
    CHECK(srm_peak_current(m) <= p->i_max_a + 0.5 * p->i_band_a + 0.01,
          "peak %g A <= i_max + band/2 + 0.01 A", srm_peak_current(m));
    CHECK(srm_peak_current(m) >= p->i_max_a, "chopping reached (peak %g A)", srm_peak_current(m));
    CHECK(min_i >= 0.0, "currents never negative (%g)", min_i);
    /* N_k = |T_k| delta_k: the pull is attractive also in the tail past alignment */
    CHECK(min_n >= 0.0 && max_n > 0.0, "radial numerators in [0, %g], min %g", max_n, min_n);
    srm_model_free(m);
}

/* Speed loop: the integral must not wind up while i_ref is saturated. */
static void test_speed_loop(const struct srm_params *p)
{
    struct srm_model *m = NULL;
    struct ives_err err;
    double omega = 40.0 / 0.316;
    if (srm_model_create(&m, p, 40.0, 0, &err) < 0) {
        CHECK(0, "create: %s", err.msg);
        return;
    }
    int64_t t = 0, dt = 1000000;
    /* Every step is checked: a failed step leaves blk_a from an earlier
     * test, whose i_ref would let the checks below pass by accident. */
    int ok = 1;
    for (int b = 0; b < 100 && ok; b++, t += dt)
        ok = srm_step(m, omega, 0.0, t, t + dt, 1e-4, &blk_a, &err) == 0;
    CHECK(ok, "saturating steps: %s", err.msg);
    CHECK_NEAR(blk_a.i_ref_a, p->i_max_a, 0.0, "saturated high");
    CHECK(srm_step(m, omega, 40.01, t, t + dt, 1e-4, &blk_a, &err) == 0, "v > v_set: %s", err.msg);
    t += dt;
    CHECK_NEAR(blk_a.i_ref_a, 0.0, 0.0, "no windup: i_ref drops at once when v > v_set");
    /* unsaturated: i_ref = kp e + ki e t_elapsed */
    double e = 0.01;
    for (int b = 0; b < 10; b++, t += dt) {
        CHECK(srm_step(m, omega, 40.0 - e, t, t + dt, 1e-4, &blk_a, &err) == 0, "PI step %d: %s",
              b, err.msg);
        double expect = p->speed_kp * e + p->speed_ki * e * 1e-3 * b;
        CHECK_NEAR(blk_a.i_ref_a, expect, 1e-9, "PI i_ref");
    }
    srm_model_free(m);
}

/* Consecutive blocks share their boundary sample; a sample does not depend
 * on how time is cut into blocks, and is the average centred on its time. */
static void test_blocks(const struct srm_params *p)
{
    struct ives_err err;
    struct srm_model *a = NULL, *b = NULL;
    double omega = 40.0 / 0.316;
    srm_model_create(&a, p, 40.0, 5000, &err);
    srm_model_create(&b, p, 40.0, 5000, &err);
    if (!a || !b) {
        CHECK(0, "create: %s", err.msg);
        goto out_free_models;
    }
    /* a: 1 ms blocks of 100 us samples; b: 0.5 ms blocks of 20 us samples */
    static double a_t[40][11];
    static double b_t[80][26];
    double prev_last = NAN, prev_last_r[IVES_NPHASE];
    int contiguous = 1;
    for (int k = 0; k < 40; k++) {
        int64_t t0 = 5000 + k * 1000000LL;
        CHECK(srm_step(a, omega, 0.0, t0, t0 + 1000000LL, 1e-4, &blk_a, &err) == 0, "a: %s", err.msg);
        CHECK(blk_a.count == 11 && blk_a.t_ns == t0 + 1000000LL, "a count/t_ns");
        if (k > 0) {
            contiguous &= blk_a.torque_nm[0] == prev_last;
            for (int ph = 0; ph < IVES_NPHASE; ph++)
                contiguous &= blk_a.radial_nm[0][ph] == prev_last_r[ph];
        }
        prev_last = blk_a.torque_nm[10];
        for (int j = 0; j < 11; j++)
            a_t[k][j] = blk_a.torque_nm[j];
        memcpy(prev_last_r, blk_a.radial_nm[10], sizeof prev_last_r);
    }
    CHECK(contiguous, "last sample of block n == first sample of block n+1");
    for (int k = 0; k < 80; k++) {
        int64_t t0 = 5000 + k * 500000LL;
        CHECK(srm_step(b, omega, 0.0, t0, t0 + 500000LL, 2e-5, &blk_b, &err) == 0, "b: %s", err.msg);
        CHECK(blk_b.count == 26, "b count");
        for (int j = 0; j < 26; j++)
            b_t[k][j] = blk_b.torque_nm[j];
    }
    /* after the start transient of the phase that is inside its dwell at t0
     * (about one electrical period, 8.3 ms), both runs are the same drive */
    double worst = 0.0, scale = 0.0;
    for (int k = 20; k < 39; k++) {
        for (int j = 0; j < 10; j++) {
            /* a's sample at t = t0 + (k ms + j 100 us) = mean of b's 5 samples at t-40..t+40 us */
            long us = k * 1000L + j * 100L;
            double mean = 0.0;
            for (int q = -2; q <= 2; q++) {
                long s = (us + 20L * q) / 20L;  /* b sample index (20 us grid) */
                mean += b_t[s / 25][s % 25];
            }
            mean /= 5.0;
            worst = fmax(worst, fabs(a_t[k][j] - mean));
            scale = fmax(scale, fabs(a_t[k][j]));
        }
    }
    CHECK(scale > 10.0, "torque is non-trivial (%g N*m)", scale);
    CHECK(worst < 1e-6 * scale, "100 us sample = mean of the five 20 us samples it spans "
          "(worst %g N*m)", worst);
    /* block errors */
    CHECK(srm_step(a, omega, 0.0, 5000 + 40000000LL, 5000 + 41000000LL, 1e-4, &blk_a, &err) == 0, "next block");
    CHECK(srm_step(a, omega, 0.0, 5000 + 42000000LL, 5000 + 43000000LL, 1e-4, &blk_a, &err) < 0,
          "gap between blocks rejected");
    CHECK(srm_step(a, NAN, 0.0, 5000 + 41000000LL, 5000 + 42000000LL, 1e-4, &blk_a, &err) < 0, "NaN omega");
    CHECK(srm_step(a, omega, INFINITY, 5000 + 41000000LL, 5000 + 42000000LL, 1e-4, &blk_a, &err) < 0, "Inf v");
    CHECK(srm_step(a, omega, 0.0, 5000 + 41000000LL, 5000 + 41000000LL, 1e-4, &blk_a, &err) < 0, "t_to <= t_from");
    CHECK(srm_step(a, omega, 0.0, 5000 + 41000000LL, 5000 + 71000000LL, 1e-4, &blk_a, &err) < 0 &&
          strstr(err.msg, "IVES_BLOCK_MAX"), "count > IVES_BLOCK_MAX: %s", err.msg);
    CHECK(srm_step(a, omega, 0.0, 5000 + 41000000LL, 5000 + 41000000LL + 150000, 1e-4, &blk_a, &err) < 0,
          "span not a multiple of dt");
    CHECK(srm_step(a, omega, 0.0, 5000 + 41000000LL, 5000 + 42000000LL, 1e-4, &blk_a, &err) == 0,
          "failed calls left the model usable: %s", err.msg);
out_free_models:
    srm_model_free(a);
    srm_model_free(b);
}

static void test_torque_stats(const struct srm_params *p)
{
    struct ives_err err;
    double omega = 40.0 / 0.316, mean = NAN, sd = NAN;
    int rc = srm_torque_stats(p, omega, 4.0, 28.0, 2, &mean, &sd, &err);
    CHECK(rc == 0, "torque stats: %s", err.msg);
    CHECK(mean > 0.0, "T_mean(4, 28) = %g N*m > 0", mean);
    CHECK(sd > 0.0, "T_std > 0 (%g)", sd);
    /* The (psi, i) loop of every stroke lies between the unaligned and the
     * aligned curve up to the peak current, so 24 strokes per revolution
     * convert at most 24 (W'_a - W'_u)(i_pk). */
    double ipk = p->i_max_a + p->i_band_a;
    double wmax = poly_int2(p->la_coef, ipk) - 0.5 * p->lu_h * ipk * ipk;
    double bound = 24.0 * wmax / (2.0 * M_PI);
    CHECK(mean < bound, "T_mean %g below the co-energy bound %g N*m", mean, bound);
    printf("T_mean(4, 28) = %.3f N*m, T_std = %.3f N*m at %.2f rad/s (bound %.1f)\n",
           mean, sd, omega, bound);
    /* commutation and chopping instants are located inside the step, so the
     * default step must give nearly the torque of a 5x finer one */
    struct srm_params fine = *p;
    fine.dt_us = p->dt_us / 5.0;
    double mean_f = NAN, sd_f = NAN;
    CHECK(srm_torque_stats(&fine, omega, 4.0, 28.0, 2, &mean_f, &sd_f, &err) == 0, "fine: %s", err.msg);
    CHECK_NEAR(mean_f, mean, 5e-4 * mean, "T_mean of the default step vs a 5x finer one");
    CHECK_NEAR(sd_f, sd, 5e-4 * sd, "T_std of the default step vs a 5x finer one");
    CHECK(srm_torque_stats(p, omega, 28.0, 4.0, 2, &mean, &sd, &err) < 0, "theta_on > theta_off rejected");
    CHECK(srm_torque_stats(p, -1.0, 4.0, 28.0, 2, &mean, &sd, &err) < 0, "omega <= 0 rejected");
}

int main(void)
{
    struct srm_params p;
    p = ives_test_defaults()->srm;
    test_inductance_profile(&p);
    test_flux(&p);
    test_torque(&p);
    test_overlap_radial(&p);
    test_uemf(&p);
    test_phase_angles();
    test_params();
    test_chopping(&p);
    test_speed_loop(&p);
    test_blocks(&p);
    test_torque_stats(&p);
    return ives_test_finish("srm");
}
