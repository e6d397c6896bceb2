/*
 * test_loop: loop_analysis against closed forms and time-domain simulation.
 *  1. first-order loop x' = -a x + u, u = -k x(t - tau): crossover
 *     w_c = sqrt(k^2 - a^2), delay margin (pi - atan(w_c / a)) / w_c; no
 *     crossover (infinite margin) for k < a; a crossover far above f_max;
 *  2. the same loop integrated as a delay-differential equation (RK4 with a
 *     history buffer): decays at 0.97 tau*, grows at 1.03 tau*;
 *  3. mass-spring-damper with delayed velocity feedback (two crossovers):
 *     closed-form margin, and the margin found by scanning tau in the
 *     time domain; a resonance narrower than the log grid; a free mass under
 *     delayed PD control (open-loop pole at 0);
 *  4. eigenvalues of a companion-form A + B_u K with known roots;
 *  5. H-inf norm of 1/(s^2 + 2 zeta w0 s + w0^2) (closed-form peak, and the
 *     DC case zeta > 1/sqrt 2), and a 2x2 MIMO system against a dense sweep
 *     computed here independently of LAPACKE;
 *  6. unstable closed loop: margin 0, H-inf +INF; input validation.
 * Units: rad/s, Hz, s.
 */
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ives_test.h"
#include "loop_analysis.h"

/* ------------------------------------------------------------- helpers */

static struct loop_system first_order(double a, double k)
{
    struct loop_system s;
    memset(&s, 0, sizeof s);
    s.n = 1;
    s.a[0] = -a;
    s.bu[0] = 1.0;
    s.k[0] = -k;
    return s;
}

/* m x'' + c x' + k x = u + w, u = -g x'(t - tau); state (x, v); z = x. */
static struct loop_system msd_velocity_feedback(double m, double k, double c, double g)
{
    struct loop_system s;
    memset(&s, 0, sizeof s);
    s.n = 2;
    s.nw = 1;
    s.nz = 1;
    s.a[0 * 2 + 1] = 1.0;
    s.a[1 * 2 + 0] = -k / m;
    s.a[1 * 2 + 1] = -c / m;
    s.bu[1] = 1.0 / m;
    s.bw[1] = 1.0 / m;
    s.c[0] = 1.0;
    s.k[1] = -g;
    return s;
}

/* Closed-form delay margin of L(s) = g s / (m s^2 + c s + k), g > c:
 * g w = |k - m w^2 + j c w| has the two roots of m w^2 -+ q w - k = 0,
 * q = sqrt(g^2 - c^2). */
static double msd_margin_closed_form(double m, double k, double c, double g, double *wc_out)
{
    double q = sqrt(g * g - c * c);
    double root = sqrt(q * q + 4.0 * m * k);
    double wcs[2] = {(-q + root) / (2.0 * m), (q + root) / (2.0 * m)};
    double best = INFINITY;
    for (int i = 0; i < 2; i++) {
        double w = wcs[i];
        double arg_l = M_PI / 2.0 - atan2(c * w, k - m * w * w);
        double phi = fmod(arg_l + M_PI, 2.0 * M_PI);
        if (phi < 0.0)
            phi += 2.0 * M_PI;
        double tau = phi / w;
        if (tau < best) {
            best = tau;
            *wc_out = w;
        }
    }
    return best;
}

/*
 * x' = A x + B_u K x(t - tau) from x = x0 (history x0 for t <= 0), RK4 with
 * h = tau / M so the delayed samples fall on stored steps; the half-step
 * delayed values by cubic Hermite interpolation from the stored x and x'.
 * Returns max ||x||_W over the last window divided by that over the first,
 * with ||x||_W^2 = sum (x_i / scale_i)^2 and windows of length `window`.
 */
static double dde_growth(const struct loop_system *s, double tau, double h_target, double t_end,
                         double window, const double *x0, const double *scale)
{
    int n = s->n;
    int m_delay = (int)ceil(tau / h_target);
    if (m_delay < 4)
        m_delay = 4;
    double h = tau / m_delay;
    long steps = (long)ceil(t_end / h);
    double *xs = malloc((size_t)(steps + 1) * (size_t)n * sizeof *xs);
    double *ds = malloc((size_t)(steps + 1) * (size_t)n * sizeof *ds);
    if (!xs || !ds) {
        free(xs);
        free(ds);
        return NAN;
    }
    /* feedback of the delayed state at step index (i - M) + frac */
    double bk[LOOP_MAX_N * LOOP_MAX_N];
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            bk[i * n + j] = s->bu[i] * s->k[j];

    memcpy(xs, x0, sizeof(double) * (size_t)n);
    double first_max = 0.0, last_max = 0.0;
    long first_end = (long)(window / h), last_start = steps - (long)(window / h);
    for (long i = 0;; i++) {
        double *x = xs + i * n;
        /* delayed states at t_i - tau, t_i + h/2 - tau, t_i + h - tau */
        double xd[3][LOOP_MAX_N];
        long j = i - m_delay;
        for (int q = 0; q < n; q++) {
            if (j < 0) {
                xd[0][q] = x0[q];
                xd[1][q] = x0[q];
            } else {
                xd[0][q] = xs[j * n + q];
                xd[1][q] = 0.5 * (xs[j * n + q] + xs[(j + 1) * n + q]) +
                           h * (ds[j * n + q] - ds[(j + 1) * n + q]) / 8.0;
            }
            xd[2][q] = j + 1 < 0 ? x0[q] : xs[(j + 1) * n + q];
        }
        double *d = ds + i * n;
        for (int r = 0; r < n; r++) {
            double sum = 0.0;
            for (int q = 0; q < n; q++)
                sum += s->a[r * n + q] * x[q] + bk[r * n + q] * xd[0][q];
            d[r] = sum;
        }
        double norm = 0.0;
        for (int q = 0; q < n; q++)
            norm += (x[q] / scale[q]) * (x[q] / scale[q]);
        norm = sqrt(norm);
        if (i <= first_end && norm > first_max)
            first_max = norm;
        if (i >= last_start && norm > last_max)
            last_max = norm;
        if (i == steps)
            break;
        double k1[LOOP_MAX_N], k2[LOOP_MAX_N], k3[LOOP_MAX_N], k4[LOOP_MAX_N], y[LOOP_MAX_N];
        const double *stage_in[4] = {NULL, k1, k2, k3};
        double *stage_out[4] = {k1, k2, k3, k4};
        const double stage_dt[4] = {0.0, 0.5 * h, 0.5 * h, h};
        const int stage_delay[4] = {0, 1, 1, 2};
        for (int st = 0; st < 4; st++) {
            for (int q = 0; q < n; q++)
                y[q] = x[q] + (st ? stage_dt[st] * stage_in[st][q] : 0.0);
            for (int r = 0; r < n; r++) {
                double sum = 0.0;
                for (int q = 0; q < n; q++)
                    sum += s->a[r * n + q] * y[q] + bk[r * n + q] * xd[stage_delay[st]][q];
                stage_out[st][r] = sum;
            }
        }
        double *xn = xs + (i + 1) * n;
        for (int q = 0; q < n; q++)
            xn[q] = x[q] + h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q]);
    }
    free(xs);
    free(ds);
    return last_max / first_max;
}

static double rel_err(double got, double want)
{
    return fabs(got - want) / fabs(want);
}

/* ------------------------------------------------- 1. first-order loop */

static void test_first_order_margin(void)
{
    const double cases[][2] = {{1.0, 2.0}, {0.5, 10.0}, {10.0, 10.5}, {3.0, 300.0}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        double a = cases[c][0], k = cases[c][1];
        struct loop_system s = first_order(a, k);
        struct loop_report r;
        struct ives_err err = {{0}, 0};
        CHECK(loop_analyse(&s, 1e-3, 1e3, &r, &err) == 0, "analyse a=%g k=%g: %s", a, k, err.msg);
        double wc = sqrt(k * k - a * a);
        double tau = (M_PI - atan(wc / a)) / wc;
        CHECK(r.closed_loop_stable, "a=%g k=%g: closed loop -a-k is stable", a, k);
        CHECK_NEAR(r.max_real_eig, -(a + k), 1e-12 * (a + k), "first-order closed-loop pole");
        CHECK(r.n_crossovers == 1, "a=%g k=%g: %d crossovers, want 1", a, k, r.n_crossovers);
        CHECK(rel_err(r.crossover_hz, wc / (2.0 * M_PI)) < 1e-6, "a=%g k=%g: crossover %.12g Hz vs %.12g",
              a, k, r.crossover_hz, wc / (2.0 * M_PI));
        CHECK(rel_err(r.delay_margin_s, tau) < 1e-6, "a=%g k=%g: delay margin %.12g s vs %.12g", a,
              k, r.delay_margin_s, tau);
        CHECK_NEAR(r.gain_at_f_min, k / hypot(a, 2.0 * M_PI * 1e-3), 1e-9 * k / a, "|L(f_min)|");
    }

    /* crossover at 16 kHz, band to 1 kHz: |L(f_max)| > 1 extends the search */
    {
        double a = 100.0, k = 1e5;
        struct loop_system s = first_order(a, k);
        struct loop_report r;
        struct ives_err err = {{0}, 0};
        CHECK(loop_analyse(&s, 1e-2, 1e3, &r, &err) == 0, "analyse: %s", err.msg);
        double wc = sqrt(k * k - a * a);
        double tau = (M_PI - atan(wc / a)) / wc;
        CHECK(r.search_f_max_hz > wc / (2.0 * M_PI), "search stopped at %g Hz below the crossover",
              r.search_f_max_hz);
        CHECK(r.n_crossovers == 1, "%d crossovers above the band, want 1", r.n_crossovers);
        CHECK(rel_err(r.delay_margin_s, tau) < 1e-6, "margin above band %.12g vs %.12g",
              r.delay_margin_s, tau);
    }

    /* k < a: |L| = k / |jw + a| < 1 everywhere */
    {
        struct loop_system s = first_order(2.0, 1.5);
        struct loop_report r;
        struct ives_err err = {{0}, 0};
        CHECK(loop_analyse(&s, 1e-3, 1e3, &r, &err) == 0, "analyse: %s", err.msg);
        CHECK(r.closed_loop_stable, "k < a is stable");
        CHECK(isinf(r.delay_margin_s) && r.delay_margin_s > 0, "k < a: margin %g, want +inf",
              r.delay_margin_s);
        CHECK(r.n_crossovers == 0 && isnan(r.crossover_hz), "k < a: %d crossovers, %g Hz",
              r.n_crossovers, r.crossover_hz);
        CHECK(r.search_f_max_hz == 1e3, "no extension without need: %g", r.search_f_max_hz);
    }

    /* loop_gain itself: L(jw) = k / (jw + a) */
    {
        double a = 1.5, k = 4.0;
        struct loop_system s = first_order(a, k);
        const double ws[] = {0.0, 0.3, 2.0, 150.0, -7.0};
        for (size_t i = 0; i < sizeof ws / sizeof ws[0]; i++) {
            double re = 0.0, im = 0.0;
            struct ives_err err = {{0}, 0};
            CHECK(loop_gain(&s, ws[i], &re, &im, &err) == 0, "loop_gain: %s", err.msg);
            double complex want = k / (I * ws[i] + a);
            CHECK_NEAR(re, creal(want), 1e-14 * k / a, "Re L");
            CHECK_NEAR(im, cimag(want), 1e-14 * k / a, "Im L");
        }
    }
}

/* ----------------------------------------- 2. first-order, time domain */

static void test_first_order_time_domain(void)
{
    const double cases[][2] = {{1.0, 2.0}, {0.5, 3.0}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        double a = cases[c][0], k = cases[c][1];
        struct loop_system s = first_order(a, k);
        struct loop_report r;
        struct ives_err err = {{0}, 0};
        CHECK(loop_analyse(&s, 1e-3, 1e3, &r, &err) == 0, "analyse: %s", err.msg);
        double period = 1.0 / r.crossover_hz;
        const double x0[1] = {1.0}, scale[1] = {1.0};
        /* 3 % either side of the margin, over 200 periods of the crossover */
        double decay = dde_growth(&s, 0.97 * r.delay_margin_s, r.delay_margin_s / 200.0,
                                  200.0 * period, period, x0, scale);
        double grow = dde_growth(&s, 1.03 * r.delay_margin_s, r.delay_margin_s / 200.0,
                                 200.0 * period, period, x0, scale);
        printf("first order a=%g k=%g tau*=%.6f s: envelope last/first %.3g at 0.97 tau*, %.3g at "
               "1.03 tau*\n", a, k, r.delay_margin_s, decay, grow);
        CHECK(decay < 0.5, "a=%g k=%g: at 0.97 tau* the envelope ratio is %g, want decay", a, k,
              decay);
        CHECK(grow > 2.0, "a=%g k=%g: at 1.03 tau* the envelope ratio is %g, want growth", a, k,
              grow);
    }
}

/* -------------------------------------------- 3. mass-spring-damper */

static bool msd_unstable_at(const struct loop_system *s, double tau, double wn)
{
    double period = 2.0 * M_PI / wn;
    const double x0[2] = {1.0, 0.0}, scale[2] = {1.0, wn};
    return dde_growth(s, tau, period / 400.0, 60.0 * period, 2.0 * period, x0, scale) > 1.0;
}

static void test_msd_delay_margin(void)
{
    double m = 1.0, wn = 2.0 * M_PI, k = wn * wn, c = 0.4, g = 3.0;
    struct loop_system s = msd_velocity_feedback(m, k, c, g);
    struct loop_report r;
    struct ives_err err = {{0}, 0};
    CHECK(loop_analyse(&s, 1e-2, 1e3, &r, &err) == 0, "analyse: %s", err.msg);
    double wc_cf = NAN;
    double tau_cf = msd_margin_closed_form(m, k, c, g, &wc_cf);
    CHECK(r.n_crossovers == 2, "velocity feedback g > c: %d crossovers, want 2", r.n_crossovers);
    CHECK(rel_err(r.delay_margin_s, tau_cf) < 1e-6, "MSD margin %.12g vs closed form %.12g",
          r.delay_margin_s, tau_cf);
    CHECK(rel_err(r.crossover_hz, wc_cf / (2.0 * M_PI)) < 1e-6, "MSD crossover %.12g vs %.12g Hz",
          r.crossover_hz, wc_cf / (2.0 * M_PI));

    /* time domain: first unstable tau on a grid of period/50, then bisection */
    double step = (2.0 * M_PI / wn) / 50.0, lo = 0.0, hi = NAN;
    for (int i = 1; i <= 200; i++) {
        if (msd_unstable_at(&s, i * step, wn)) {
            hi = i * step;
            break;
        }
        lo = i * step;
    }
    CHECK(isfinite(hi), "time domain: no unstable delay up to %g s", 200 * step);
    if (isfinite(hi)) {
        for (int it = 0; it < 12; it++) {
            double mid = 0.5 * (lo + hi);
            if (msd_unstable_at(&s, mid, wn))
                hi = mid;
            else
                lo = mid;
        }
        double tau_td = 0.5 * (lo + hi);
        printf("MSD velocity feedback: delay margin %.6f s (loop_analyse), %.6f s (time-domain "
               "scan)\n", r.delay_margin_s, tau_td);
        CHECK(rel_err(tau_td, r.delay_margin_s) < 0.02, "time-domain margin %.6g vs %.6g", tau_td,
              r.delay_margin_s);
    }
}

/* A resonance at 50 Hz with zeta = 1e-4: |L| > 1 only over 0.04 % of w,
 * far narrower than the 1.2 % log-grid spacing. */
static void test_narrow_resonance(void)
{
    double m = 1.0, wn = 2.0 * M_PI * 50.0, k = wn * wn, c = 2.0 * 1e-4 * wn, g = 2.0 * c;
    struct loop_system s = msd_velocity_feedback(m, k, c, g);
    struct loop_report r;
    struct ives_err err = {{0}, 0};
    CHECK(loop_analyse(&s, 1e-1, 1e3, &r, &err) == 0, "analyse: %s", err.msg);
    double wc_cf = NAN;
    double tau_cf = msd_margin_closed_form(m, k, c, g, &wc_cf);
    CHECK(r.n_crossovers == 2, "narrow resonance: %d crossovers, want 2", r.n_crossovers);
    CHECK(rel_err(r.delay_margin_s, tau_cf) < 1e-6, "narrow resonance margin %.12g vs %.12g",
          r.delay_margin_s, tau_cf);
}

/* m x'' = u, u = -kp x(t - tau) - kd x'(t - tau): L = (kp + kd s) / (m s^2),
 * the open-loop double pole at 0; crossover m w^2 = |kp + j kd w|,
 * tau* = atan(kd w / kp) / w. */
static void test_free_mass_pd(void)
{
    double m = 2.0, kp = 800.0, kd = 40.0;
    struct loop_system s;
    memset(&s, 0, sizeof s);
    s.n = 2;
    s.a[1] = 1.0;
    s.bu[1] = 1.0 / m;
    s.k[0] = -kp;
    s.k[1] = -kd;
    struct loop_report r;
    struct ives_err err = {{0}, 0};
    CHECK(loop_analyse(&s, 1e-3, 1e3, &r, &err) == 0, "analyse: %s", err.msg);
    double w2 = (kd * kd + sqrt(kd * kd * kd * kd + 4.0 * m * m * kp * kp)) / (2.0 * m * m);
    double wc = sqrt(w2);
    double tau = atan(kd * wc / kp) / wc;
    CHECK(r.closed_loop_stable, "PD on a free mass is stable");
    CHECK(r.gain_at_f_min > 1e6, "|L| at f_min = %g: a double pole at 0 should make it huge",
          r.gain_at_f_min);
    CHECK(r.n_crossovers == 1, "free mass PD: %d crossovers", r.n_crossovers);
    CHECK(rel_err(r.delay_margin_s, tau) < 1e-6, "free mass PD margin %.12g vs %.12g",
          r.delay_margin_s, tau);

    double re = 0.0, im = 0.0;
    CHECK(loop_gain(&s, 0.0, &re, &im, &err) < 0, "L(j0) with a pole at 0 must be refused");
    CHECK(strstr(err.msg, "singular") != NULL, "message: %s", err.msg);
}

/* ------------------------------------------------ 4. eigenvalues */

static void test_companion_eigs(void)
{
    /* roots -1, -2, -3, -1 +- 2j, -0.5 +- 10j */
    const double roots[][2] = {{-1, 0}, {-2, 0}, {-3, 0}, {-1, 2}, {-1, -2}, {-0.5, 10},
                               {-0.5, -10}};
    enum { NR = sizeof roots / sizeof roots[0] };
    double complex poly[NR + 1] = {1.0}; /* poly[i]: coefficient of s^i, monic built up */
    int deg = 0;
    for (int r = 0; r < NR; r++) {
        double complex root = CMPLX(roots[r][0], roots[r][1]);
        for (int i = deg + 1; i >= 1; i--)
            poly[i] = poly[i - 1] - root * poly[i];
        poly[0] = -root * poly[0];
        deg++;
    }
    struct loop_system s;
    memset(&s, 0, sizeof s);
    s.n = NR;
    for (int i = 0; i + 1 < NR; i++)
        s.a[i * NR + i + 1] = 1.0;
    s.bu[NR - 1] = 1.0;
    for (int j = 0; j < NR; j++)
        s.k[j] = -creal(poly[j]);
    double re[LOOP_MAX_N], im[LOOP_MAX_N];
    struct ives_err err = {{0}, 0};
    CHECK(loop_closed_loop_eigs(&s, re, im, &err) == 0, "eigs: %s", err.msg);
    /* each known root has its own computed eigenvalue within 1e-8 */
    bool used[NR] = {false};
    for (int r = 0; r < NR; r++) {
        int nearest = -1;
        double dist = INFINITY;
        for (int i = 0; i < NR; i++) {
            double d = hypot(re[i] - roots[r][0], im[i] - roots[r][1]);
            if (!used[i] && d < dist) {
                dist = d;
                nearest = i;
            }
        }
        if (nearest >= 0)
            used[nearest] = true;
        CHECK(dist < 1e-8, "root %g%+gj: nearest eigenvalue %.3g away", roots[r][0], roots[r][1],
              dist);
    }
    struct loop_report r;
    CHECK(loop_analyse(&s, 1e-3, 1e3, &r, &err) == 0, "analyse: %s", err.msg);
    CHECK_NEAR(r.max_real_eig, -0.5, 1e-8, "max real part of the companion roots");
}

/* ------------------------------------------------------- 5. H-inf */

/* Double integrator closed by K = [-w0^2, -2 zeta w0]; C + D K = [1 0]. */
static void test_hinf_second_order(void)
{
    double w0 = 2.0 * M_PI * 3.0;
    const double zetas[] = {0.3, 0.05, 0.002, 0.9};
    for (size_t i = 0; i < sizeof zetas / sizeof zetas[0]; i++) {
        double zeta = zetas[i];
        struct loop_system s;
        memset(&s, 0, sizeof s);
        s.n = 2;
        s.nw = 1;
        s.nz = 1;
        s.a[1] = 1.0;
        s.bu[1] = 1.0;
        s.bw[1] = 1.0;
        s.k[0] = -w0 * w0;
        s.k[1] = -2.0 * zeta * w0;
        s.d[0] = 0.5;
        s.c[0] = 1.0 - s.d[0] * s.k[0];
        s.c[1] = -s.d[0] * s.k[1];
        struct loop_report r;
        struct ives_err err = {{0}, 0};
        CHECK(loop_analyse(&s, 1e-2, 1e3, &r, &err) == 0, "analyse: %s", err.msg);
        if (zeta < 1.0 / sqrt(2.0)) {
            double peak = 1.0 / (2.0 * zeta * sqrt(1.0 - zeta * zeta)) / (w0 * w0);
            double w_peak = w0 * sqrt(1.0 - 2.0 * zeta * zeta);
            CHECK(rel_err(r.hinf_norm, peak) < 1e-4, "zeta=%g: H-inf %.12g vs %.12g", zeta,
                  r.hinf_norm, peak);
            CHECK(rel_err(r.hinf_peak_hz, w_peak / (2.0 * M_PI)) < 1e-4,
                  "zeta=%g: peak at %.12g Hz vs %.12g", zeta, r.hinf_peak_hz,
                  w_peak / (2.0 * M_PI));
        } else {
            CHECK(rel_err(r.hinf_norm, 1.0 / (w0 * w0)) < 1e-9, "zeta=%g: H-inf %.12g vs DC %.12g",
                  zeta, r.hinf_norm, 1.0 / (w0 * w0));
            CHECK(r.hinf_peak_hz == 0.0, "zeta=%g: peak at %g Hz, want DC", zeta, r.hinf_peak_hz);
        }
    }
}

/* sigma_max of (C + D K)(jwI - Acl)^-1 B_w for nz = nw = 2, by Gaussian
 * elimination with partial pivoting and the 2x2 closed form. */
static double brute_sigma_max(const struct loop_system *s, double w)
{
    int n = s->n;
    double complex m[LOOP_MAX_N][LOOP_MAX_N + 2];
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++)
            m[i][j] = (i == j ? I * w : 0.0) - (s->a[i * n + j] + s->bu[i] * s->k[j]);
        m[i][n] = s->bw[i * 2 + 0];
        m[i][n + 1] = s->bw[i * 2 + 1];
    }
    for (int col = 0; col < n; col++) {
        int piv = col;
        for (int i = col + 1; i < n; i++)
            if (cabs(m[i][col]) > cabs(m[piv][col]))
                piv = i;
        for (int j = 0; j < n + 2; j++) {
            double complex t = m[col][j];
            m[col][j] = m[piv][j];
            m[piv][j] = t;
        }
        for (int i = col + 1; i < n; i++) {
            double complex f = m[i][col] / m[col][col];
            for (int j = col; j < n + 2; j++)
                m[i][j] -= f * m[col][j];
        }
    }
    double complex x[LOOP_MAX_N][2];
    for (int i = n - 1; i >= 0; i--)
        for (int r = 0; r < 2; r++) {
            double complex sum = m[i][n + r];
            for (int j = i + 1; j < n; j++)
                sum -= m[i][j] * x[j][r];
            x[i][r] = sum / m[i][i];
        }
    double complex g[2][2];
    for (int i = 0; i < 2; i++)
        for (int r = 0; r < 2; r++) {
            double complex sum = 0.0;
            for (int j = 0; j < n; j++)
                sum += (s->c[i * n + j] + s->d[i] * s->k[j]) * x[j][r];
            g[i][r] = sum;
        }
    /* G^H G = [p q; conj(q) t] */
    double p = creal(conj(g[0][0]) * g[0][0] + conj(g[1][0]) * g[1][0]);
    double t = creal(conj(g[0][1]) * g[0][1] + conj(g[1][1]) * g[1][1]);
    double complex q = conj(g[0][0]) * g[0][1] + conj(g[1][0]) * g[1][1];
    double lam = 0.5 * (p + t) + sqrt(0.25 * (p - t) * (p - t) + creal(q * conj(q)));
    return sqrt(lam);
}

static void test_hinf_mimo(void)
{
    /* two masses: ground -k1,c1- m1 -k2,c2- m2; u and w1 on m1, w2 on m2 */
    double m1 = 1.0, m2 = 0.5, k1 = 100.0, k2 = 400.0, c1 = 0.5, c2 = 0.2;
    struct loop_system s;
    memset(&s, 0, sizeof s);
    s.n = 4;
    s.nw = 2;
    s.nz = 2;
    double *a = s.a; /* x = [x1 x2 v1 v2] */
    a[0 * 4 + 2] = 1.0;
    a[1 * 4 + 3] = 1.0;
    a[2 * 4 + 0] = -(k1 + k2) / m1;
    a[2 * 4 + 1] = k2 / m1;
    a[2 * 4 + 2] = -(c1 + c2) / m1;
    a[2 * 4 + 3] = c2 / m1;
    a[3 * 4 + 0] = k2 / m2;
    a[3 * 4 + 1] = -k2 / m2;
    a[3 * 4 + 2] = c2 / m2;
    a[3 * 4 + 3] = -c2 / m2;
    s.bu[2] = 1.0 / m1;
    s.bw[2 * 2 + 0] = 1.0 / m1;
    s.bw[3 * 2 + 1] = 1.0 / m2;
    s.c[0 * 4 + 0] = 1.0;
    s.c[1 * 4 + 1] = 1.0;
    s.c[1 * 4 + 3] = 0.01;
    s.d[0] = 0.002;
    s.k[0] = -20.0;
    s.k[2] = -3.0;
    struct loop_report r;
    struct ives_err err = {{0}, 0};
    double f_min = 1e-2, f_max = 1e2;
    CHECK(loop_analyse(&s, f_min, f_max, &r, &err) == 0, "analyse: %s", err.msg);
    CHECK(r.closed_loop_stable, "two-mass loop should be stable");
    double best = brute_sigma_max(&s, 0.0), best_w = 0.0;
    const int n_dense = 400000;
    double w_lo = 2.0 * M_PI * f_min, w_hi = 2.0 * M_PI * f_max;
    for (int i = 0; i <= n_dense; i++) {
        double w = w_lo * pow(w_hi / w_lo, (double)i / n_dense);
        double g = brute_sigma_max(&s, w);
        if (g > best) {
            best = g;
            best_w = w;
        }
    }
    printf("2x2 MIMO: H-inf %.10g at %.6f Hz (loop_analyse), %.10g at %.6f Hz (dense sweep)\n",
           r.hinf_norm, r.hinf_peak_hz, best, best_w / (2.0 * M_PI));
    CHECK(rel_err(r.hinf_norm, best) < 1e-4, "MIMO H-inf %.10g vs dense %.10g", r.hinf_norm, best);
    CHECK(r.hinf_norm >= best * (1.0 - 1e-12), "refined peak %.12g below a dense sample %.12g",
          r.hinf_norm, best);
    CHECK(rel_err(r.hinf_peak_hz, best_w / (2.0 * M_PI)) < 1e-3, "MIMO peak %.8g vs %.8g Hz",
          r.hinf_peak_hz, best_w / (2.0 * M_PI));
}

/* --------------------------------------- 6. unstable loop, validation */

static void test_unstable_and_validation(void)
{
    struct loop_system s;
    memset(&s, 0, sizeof s);
    s.n = 2;
    s.nw = 1;
    s.nz = 1;
    s.a[1] = 1.0;
    s.a[2] = 1.0; /* eigenvalues +-1 */
    s.bu[1] = 1.0;
    s.bw[1] = 1.0;
    s.c[0] = 1.0;
    struct loop_report r;
    struct ives_err err = {{0}, 0};
    CHECK(loop_analyse(&s, 1e-2, 1e2, &r, &err) == 0, "unstable loop is reported, not an error: %s",
          err.msg);
    CHECK(!r.closed_loop_stable, "eigenvalue +1: unstable");
    CHECK_NEAR(r.max_real_eig, 1.0, 1e-12, "max real eigenvalue");
    CHECK(r.delay_margin_s == 0.0, "unstable: delay margin %g, want 0", r.delay_margin_s);
    CHECK(isinf(r.hinf_norm) && r.hinf_norm > 0, "unstable: H-inf %g, want +inf", r.hinf_norm);

    /* an uncontrolled free mass: double eigenvalue 0 is not Hurwitz */
    memset(&s, 0, sizeof s);
    s.n = 2;
    s.a[1] = 1.0;
    s.bu[1] = 1.0;
    CHECK(loop_analyse(&s, 1e-2, 1e2, &r, &err) == 0, "free mass: %s", err.msg);
    CHECK(!r.closed_loop_stable && r.delay_margin_s == 0.0, "free mass without feedback: "
          "stable %d, margin %g", r.closed_loop_stable, r.delay_margin_s);

    /* a pole at -1e-15 1/s next to one at -1e3: below dgeev's resolution
     * eps ||A + B_u K||, so it counts as marginal (not Hurwitz) */
    memset(&s, 0, sizeof s);
    s.n = 2;
    s.a[0] = -1e-15;
    s.a[3] = -1e3;
    s.bu[1] = 1.0;
    CHECK(loop_analyse(&s, 1e-2, 1e2, &r, &err) == 0, "marginal pole: %s", err.msg);
    CHECK(!r.closed_loop_stable, "pole at -1e-15 with ||A|| = 1e3 reported stable");

    struct loop_system bad = first_order(1.0, 2.0);
    bad.a[0] = NAN;
    CHECK(loop_analyse(&bad, 1e-2, 1e2, &r, &err) < 0, "NaN in A accepted");
    CHECK(strstr(err.msg, "a[0][0]") != NULL, "message names the entry: %s", err.msg);
    bad = first_order(1.0, 2.0);
    bad.k[0] = INFINITY;
    CHECK(loop_analyse(&bad, 1e-2, 1e2, &r, &err) < 0, "Inf in K accepted");
    CHECK(strstr(err.msg, "k[0][0]") != NULL, "message names the entry: %s", err.msg);
    bad = first_order(1.0, 2.0);
    bad.n = 0;
    CHECK(loop_analyse(&bad, 1e-2, 1e2, &r, &err) < 0, "n = 0 accepted");
    bad.n = LOOP_MAX_N + 1;
    CHECK(loop_analyse(&bad, 1e-2, 1e2, &r, &err) < 0, "n > LOOP_MAX_N accepted");
    bad = first_order(1.0, 2.0);
    CHECK(loop_analyse(&bad, 10.0, 10.0, &r, &err) < 0, "f_min = f_max accepted");
    CHECK(loop_analyse(&bad, 0.0, 10.0, &r, &err) < 0, "f_min = 0 accepted");
    CHECK(loop_analyse(&bad, 1.0, NAN, &r, &err) < 0, "f_max NaN accepted");
    CHECK(strstr(err.msg, "f_max_hz") != NULL, "message names the band: %s", err.msg);
    double re, im;
    CHECK(loop_gain(&bad, NAN, &re, &im, &err) < 0, "w NaN accepted");
}

int main(void)
{
    test_first_order_margin();
    test_first_order_time_domain();
    test_msd_delay_margin();
    test_narrow_resonance();
    test_free_mass_pd();
    test_companion_eigs();
    test_hinf_second_order();
    test_hinf_mimo();
    test_unstable_and_validation();
    return ives_test_finish("loop");
}
