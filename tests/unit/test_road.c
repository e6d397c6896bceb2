/*
 * test_road: physics checks of the road model (paper eq. 11, ISO 8608).
 * - the generated ISO profile has the ISO PSD, band by band (FFTW periodogram),
 *   and the analytic variance G_d(n0) n0^2 (1/n_min - 1/n_max);
 * - the sampled grid equals the direct sum of eq. 11 within the interpolation bound;
 * - seeds reproduce / change the profile; sine, bump and csv profiles; the
 *   exchange window against the model. Units: m, cycle/m, m^3.
 */
#include <fftw3.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "ives_scenario.h"
#include "ives_test.h"
#include "road_model.h"


static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Bounds on |z''|, |z'''|, |z''''| from the harmonics: sum a_k (2 pi n_k)^p. */
static void derivative_bounds(const struct road_model *m, int harmonics,
                              double *d2, double *d3, double *d4)
{
    *d2 = *d3 = *d4 = 0.0;
    for (int k = 0; k < harmonics; k++) {
        double n, a, phi;
        if (road_iso_harmonic(m, k, &n, &a, &phi, NULL) < 0)
            return;
        double w = 2.0 * M_PI * n;
        *d2 += a * w * w;
        *d3 += a * w * w * w;
        *d4 += a * w * w * w * w;
    }
}

/* Catmull-Rom error bound on [x1, x2]: slope estimates (f2-f0)/(2h) err by
 * <= h^2 |f'''|/6, weighted by the Hermite slope bases (sum <= h/4), plus the
 * exact-slope Hermite remainder h^4 |f''''|/384. */
static double catmull_rom_bound(double h, double d3, double d4)
{
    return h * h * h * d3 / 24.0 + h * h * h * h * d4 / 384.0;
}

/* road_elevation, or NaN (which fails every comparison) when the read fails,
 * so that a check cannot pass on a value left over from an earlier read. */
static double elevation(const struct road_model *m, double x)
{
    struct ives_err err = {"", 0};
    double z;
    if (road_elevation(m, x, &z, &err) < 0) {
        fprintf(stderr, "road_elevation(%g): %s\n", x, err.msg);
        return NAN;
    }
    return z;
}

/* The larger of two errors; a NaN (a failed read) sticks, so the check fails. */
static double worst_of(double worst, double err)
{
    return isnan(worst) || isnan(err) ? NAN : fmax(worst, err);
}

/* Eq. 11 summed directly from the model's harmonics, m. */
static double eq11_direct_sum(const struct road_model *m, int harmonics, double x)
{
    double z = 0.0;
    for (int k = 0; k < harmonics; k++) {
        double n, a, phi;
        if (road_iso_harmonic(m, k, &n, &a, &phi, NULL) < 0)
            return NAN;
        z += a * sin(2.0 * M_PI * n * x + phi);
    }
    return z;
}

/* 1. PSD of an ISO class B profile against G_d, band by band, and variance. */
static void test_iso_psd(void)
{
    struct road_params p;
    p = ives_test_defaults()->road;
    p.dx_m = 0.05;  /* Nyquist 10 cycle/m, well above n_max = 2.83 */
    double dn = (p.n_max_cpm - p.n_min_cpm) / p.harmonics;
    /* Eight repeat lengths 1/dn: every difference frequency n_k - n_l is a
     * multiple of dn, so cross terms average out and the realised variance
     * is sum a_k^2 / 2 rather than a random number near it. */
    double length = 8.0 / dn;
    int n = (int)floor(length / p.dx_m);
    if (n % 2)
        n--;
    struct road_model *m = NULL;
    struct ives_err err = {"", 0};
    int rc = road_model_create(&m, &p, 40.0, 0.0, length, &err);
    CHECK(rc == 0, "create: %s", err.msg);
    if (rc != 0)
        return;

    double *x = fftw_alloc_real((size_t)n);
    fftw_complex *spec = fftw_alloc_complex((size_t)n / 2 + 1);
    double mean = 0.0;
    for (int j = 0; j < n; j++) {
        rc = road_elevation(m, j * p.dx_m, &x[j], &err);
        if (rc != 0)
            break;
        mean += x[j];
    }
    CHECK(rc == 0, "elevation: %s", err.msg);
    mean /= n;
    double var = 0.0, wvar = 0.0, sum_w2 = 0.0;
    for (int j = 0; j < n; j++) {
        x[j] -= mean;
        var += x[j] * x[j];
        double w = 0.5 - 0.5 * cos(2.0 * M_PI * j / n);  /* periodic Hann */
        wvar += w * w * x[j] * x[j];
        sum_w2 += w * w;
        x[j] *= w;
    }
    var /= n;
    wvar /= sum_w2;

    fftw_plan plan = fftw_plan_dft_r2c_1d(n, x, spec, FFTW_ESTIMATE);
    fftw_execute(plan);
    /* One-sided PSD, m^3: P_k = 2 |X_k|^2 dx / sum w^2, so that sum P_k df is
     * the window-weighted mean square (Parseval). */
    double df = 1.0 / (n * p.dx_m);
    int nbins = n / 2 + 1;
    double *psd = malloc((size_t)nbins * sizeof *psd);
    double psd_integral = 0.0;
    for (int k = 0; k < nbins; k++) {
        double mag2 = spec[k][0] * spec[k][0] + spec[k][1] * spec[k][1];
        double one_sided = (k == 0 || k == n / 2) ? 1.0 : 2.0;
        psd[k] = one_sided * mag2 * p.dx_m / sum_w2;
        psd_integral += psd[k] * df;
    }
    CHECK_NEAR(psd_integral / wvar, 1.0, 1e-9, "PSD integral / windowed mean square");
    CHECK_NEAR(psd_integral / var, 1.0, 0.03, "PSD integral / variance");

    double sigma2 = road_iso_band_variance(p.iso_class, p.n_min_cpm, p.n_max_cpm);
    CHECK_NEAR(var / sigma2, 1.0, 0.05, "variance / G_d(n0) n0^2 (1/n_min - 1/n_max)");
    printf("iso B: sigma %.4f mm (analytic %.4f mm), repeat length %.1f m\n",
           1e3 * sqrt(var), 1e3 * sqrt(sigma2), 1.0 / dn);

    /* Octave bands from n_min. The synthetic spectrum is one line per bin
     * [n_min + (k-1) dn, n_min + k dn); an edge inside a bin would hand that
     * bin's whole power to one side (an error up to dn / band width, not a
     * model error), so each edge is moved to the nearest bin edge. */
    double worst = 0.0;
    int bands = 0;
    for (double lo_nom = p.n_min_cpm; 2.0 * lo_nom <= p.n_max_cpm; lo_nom *= 2.0) {
        double lo = p.n_min_cpm + round((lo_nom - p.n_min_cpm) / dn) * dn;
        double hi = p.n_min_cpm + round((2.0 * lo_nom - p.n_min_cpm) / dn) * dn;
        double est = 0.0;
        for (int k = 1; k < nbins; k++) {
            double f = k * df;
            if (f >= lo && f < hi)
                est += psd[k] * df;
        }
        double g0 = road_iso_gd0(p.iso_class);
        double ref = g0 * 0.01 * (1.0 / lo - 1.0 / hi);  /* integral of G_d */
        double rel = est / ref - 1.0;
        CHECK(fabs(rel) <= 0.15, "band [%.4f, %.4f] cycle/m: power %.4g vs G_d integral %.4g (%.1f%%)",
              lo, hi, est, ref, 100.0 * rel);
        if (fabs(rel) > worst)
            worst = fabs(rel);
        bands++;
    }
    CHECK(bands == 8, "expected 8 octave bands in [0.011, 2.83], got %d", bands);
    printf("iso B: %d octave bands, worst band-power error %.2f%%\n", bands, 100.0 * worst);

    /* The band outside [n_min, n_max] holds no power (no aliasing, no
     * leakage from the interpolation): above 2 n_max the PSD is ~0. */
    double above = 0.0;
    for (int k = 1; k < nbins; k++)
        if (k * df > 2.0 * p.n_max_cpm)
            above += psd[k] * df;
    CHECK(above < 1e-6 * var, "power above 2 n_max: %.3g m^2 (variance %.3g)", above, var);

    free(psd);
    fftw_destroy_plan(plan);
    fftw_free(spec);
    fftw_free(x);
    road_model_free(m);
    fftw_cleanup();
}

/* The grid (rotation recurrence + Catmull-Rom) equals eq. 11 summed directly. */
static void test_iso_direct_sum(void)
{
    struct road_params p;
    p = ives_test_defaults()->road;
    struct road_model *m = NULL;
    struct ives_err err = {"", 0};
    double t0 = now_s();
    int rc = road_model_create(&m, &p, 40.0, 0.0, 130.0, &err);
    double t1 = now_s();
    CHECK(rc == 0, "create: %s", err.msg);
    if (rc != 0)
        return;
    printf("iso create, M=%d, dx=%g m, 0..130 m: %.1f ms\n", p.harmonics, p.dx_m, 1e3 * (t1 - t0));

    double dn = (p.n_max_cpm - p.n_min_cpm) / p.harmonics;
    double sum_a2 = 0.0, mean_phi = 0.0;
    for (int k = 0; k < p.harmonics; k++) {
        double n, a, phi;
        CHECK(road_iso_harmonic(m, k, &n, &a, &phi, &err) == 0, "harmonic %d: %s", k, err.msg);
        CHECK_NEAR(n, p.n_min_cpm + (k + 0.5) * dn, 1e-12, "n_k");
        CHECK_NEAR(a, sqrt(2.0 * road_iso_psd(p.iso_class, n) * dn), 1e-15, "a_k");
        CHECK(phi >= 0.0 && phi < 2.0 * M_PI, "phase %d = %g outside [0, 2 pi)", k, phi);
        sum_a2 += 0.5 * a * a;
        mean_phi += phi / p.harmonics;
    }
    /* Midpoint rule of the 1/n^2 integral: a little below it, within 1%. */
    double sigma2 = road_iso_band_variance(p.iso_class, p.n_min_cpm, p.n_max_cpm);
    CHECK_NEAR(sum_a2 / sigma2, 1.0, 0.01, "sum a_k^2/2 / analytic band variance");
    CHECK_NEAR(mean_phi, M_PI, 0.3, "mean phase (uniform on [0, 2 pi))");

    double d2, d3, d4;
    derivative_bounds(m, p.harmonics, &d2, &d3, &d4);
    double bound = catmull_rom_bound(p.dx_m, d3, d4) + 1e-11;
    double worst = 0.0;
    for (int i = 0; i < 600; i++) {
        double x = 130.0 * (i + 0.37) / 600.0;  /* mostly between grid points */
        double z = 0.0;
        CHECK(road_elevation(m, x, &z, &err) == 0, "elevation: %s", err.msg);
        /* the model levels the profile at x = 0 (z_r(0) = 0) */
        double direct = eq11_direct_sum(m, p.harmonics, x) - road_level_offset(m);
        worst = worst_of(worst, fabs(z - direct));
    }
    CHECK(worst <= bound, "grid vs direct eq. 11 sum: %.3g m > bound %.3g m", worst, bound);
    printf("iso grid vs direct sum: max %.3g m (Catmull-Rom bound %.3g m)\n", worst, bound);

    /* On grid points the recurrence itself is compared (no interpolation). */
    double worst_grid = 0.0;
    for (int i = 0; i < 200; i++) {
        double x = 0.005 * (double)(i * 127 + 3);
        double z = elevation(m, x), direct = eq11_direct_sum(m, p.harmonics, x) - road_level_offset(m);
        worst_grid = worst_of(worst_grid, fabs(z - direct));
    }
    CHECK(worst_grid < 1e-11, "recurrence vs direct sum on grid points: %.3g m", worst_grid);
    CHECK(elevation(m, 0.0) == 0.0, "the profile is levelled at the start: z_r(0) = %g m", elevation(m, 0.0));
    CHECK_NEAR(road_level_offset(m), eq11_direct_sum(m, p.harmonics, 0.0), 1e-11,
               "the levelling offset is the eq. 11 sum at x = 0");

    /* Outside the built range the model refuses, naming the range. */
    double z;
    err.msg[0] = '\0';
    CHECK(road_elevation(m, 130.001, &z, &err) < 0 && strstr(err.msg, "130") != NULL,
          "read beyond x_max: '%s'", err.msg);
    CHECK(road_elevation(m, NAN, &z, &err) < 0, "NaN position accepted");
    road_model_free(m);
}

/* 2. Same seed: bitwise the same; another seed: a different road. */
static void test_seed(void)
{
    struct road_params p;
    p = ives_test_defaults()->road;
    struct road_model *a = NULL, *b = NULL, *c = NULL;
    struct ives_err err = {"", 0};
    CHECK(road_model_create(&a, &p, 40.0, 0.0, 50.0, &err) == 0, "a: %s", err.msg);
    CHECK(road_model_create(&b, &p, 40.0, 0.0, 50.0, &err) == 0, "b: %s", err.msg);
    p.seed = 2;
    CHECK(road_model_create(&c, &p, 40.0, 0.0, 50.0, &err) == 0, "c: %s", err.msg);
    if (!a || !b || !c)
        goto out_free_models;
    int identical = 1;
    double max_diff = 0.0;
    for (int i = 0; i < 5000; i++) {
        double x = 0.01 * i + 0.0013;  /* up to 49.99 m, inside the built [0, 50] m */
        double za = elevation(a, x), zb = elevation(b, x), zc = elevation(c, x);
        if (isnan(za) || memcmp(&za, &zb, sizeof za) != 0)
            identical = 0;
        if (fabs(za - zc) > max_diff)
            max_diff = fabs(za - zc);
    }
    CHECK(identical, "seed 1 twice gave different profiles");
    CHECK(max_diff > 1e-3, "seeds 1 and 2 differ by only %.3g m", max_diff);
out_free_models:
    road_model_free(a);
    road_model_free(b);
    road_model_free(c);
}

/* 3. ISO 8608 table and slope. */
static void test_iso_table(void)
{
    CHECK_NEAR(road_iso_psd(0, 0.1), 16e-6, 1e-18, "G_d(n0) class A");
    CHECK_NEAR(road_iso_psd(7, 0.1), 262144e-6, 1e-15, "G_d(n0) class H");
    CHECK_NEAR(road_iso_gd0(1), 64e-6, 1e-18, "G_d(n0) class B");
    CHECK_NEAR(road_iso_gd0(4), 4096e-6, 1e-16, "G_d(n0) class E");
    CHECK(isnan(road_iso_gd0(8)) && isnan(road_iso_gd0(-1)), "class outside A..H accepted");
    /* Waviness 2: a decade of n is two decades of G_d. */
    double slope = log10(road_iso_psd(2, 1.0) / road_iso_psd(2, 0.01)) / 2.0;
    CHECK_NEAR(slope, -2.0, 1e-12, "log-log slope of G_d");
    CHECK_NEAR(road_iso_psd(1, 0.2) / road_iso_psd(1, 0.1), 0.25, 1e-15, "G_d(2 n0)/G_d(n0)");
    /* Band variance against a numerical integral of G_d (log-spaced midpoints). */
    double lo = 0.011, hi = 2.83, integral = 0.0;
    int steps = 200000;
    double r = pow(hi / lo, 1.0 / steps);
    for (int i = 0; i < steps; i++) {
        double a = lo * pow(r, i), b = a * r;
        integral += road_iso_psd(1, sqrt(a * b)) * (b - a);
    }
    CHECK_NEAR(road_iso_band_variance(1, lo, hi) / integral, 1.0, 1e-6, "band variance formula");
    CHECK_NEAR(sqrt(road_iso_band_variance(1, lo, hi)), 7.613e-3, 1e-5, "class B sigma");
}

static int write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    fputs(text, f);
    return fclose(f);
}

/* 4. sine, bump, csv. */
static void test_simple_profiles(void)
{
    struct road_params p;
    struct road_model *m = NULL;
    struct ives_err err = {"", 0};
    double z = 0.0;

    p = ives_test_defaults()->road;
    p.profile = ROAD_PROFILE_SINE;
    p.sine_amplitude_m = 0.02;
    p.sine_frequency_hz = 5.0;  /* at 20 m/s: wavelength 4 m */
    CHECK(road_model_create(&m, &p, 20.0, 0.0, 100.0, &err) == 0, "sine: %s", err.msg);
    if (m) {
        z = elevation(m, 1.0);
        CHECK_NEAR(z, 0.02, 1e-15, "sine crest at a quarter wavelength");
        z = elevation(m, 2.0);
        CHECK_NEAR(z, 0.0, 1e-15, "sine zero at half a wavelength");
        z = elevation(m, 7.0);
        CHECK_NEAR(z, -0.02, 1e-15, "sine trough at 7/4 wavelengths");
        z = elevation(m, 0.5);
        CHECK_NEAR(z, 0.02 * sqrt(0.5), 1e-15, "sine at 1/8 wavelength");
        CHECK(road_elevation(m, -0.1, &z, &err) < 0, "sine read before x_min accepted");
        road_model_free(m);
        m = NULL;
    }
    CHECK(road_model_create(&m, &p, 0.0, 0.0, 100.0, &err) < 0 && strstr(err.msg, "speed"),
          "sine at zero speed: '%s'", err.msg);

    p = ives_test_defaults()->road;
    p.profile = ROAD_PROFILE_BUMP;
    p.bump_start_m = 10.0;
    p.bump_length_m = 0.5;
    p.bump_height_m = 0.05;
    CHECK(road_model_create(&m, &p, 20.0, 0.0, 100.0, &err) == 0, "bump: %s", err.msg);
    if (m) {
        z = elevation(m, 10.25);
        CHECK_NEAR(z, 0.05, 1e-15, "bump top");
        z = elevation(m, 10.125);
        CHECK_NEAR(z, 0.05 * sqrt(0.5), 1e-15, "bump at a quarter length");
        z = elevation(m, 9.999);
        CHECK(z == 0.0, "bump before its start: %g", z);
        z = elevation(m, 10.501);
        CHECK(z == 0.0, "bump after its end: %g", z);
        z = elevation(m, 50.0);
        CHECK(z == 0.0, "bump far away: %g", z);
        road_model_free(m);
        m = NULL;
    }

    char dir[200];
    if (!ives_test_mkdtemp(dir, sizeof dir, "road-test")) {
        CHECK(0, "mkdtemp failed");
        return;
    }
    char good[256], bad[256], bad2[256], one[256];
    snprintf(good, sizeof good, "%s/road.csv", dir);
    snprintf(bad, sizeof bad, "%s/bad.csv", dir);
    snprintf(bad2, sizeof bad2, "%s/bad2.csv", dir);
    snprintf(one, sizeof one, "%s/one.csv", dir);
    write_file(good, "# measured road\ndistance_m,elevation_m\n\n0,0\n1.0, 0.01\n  2.5 ,-0.02\r\n\n4,0\n");
    write_file(bad, "distance_m,elevation_m\n0,0\n1,0\n# c\n\n3.5,0.01\n3.0,0.02\n");
    write_file(bad2, "0,0\n1,0.01\n2,abc\n");
    write_file(one, "# only one row\n0,0\n");

    p = ives_test_defaults()->road;
    p.profile = ROAD_PROFILE_CSV;
    snprintf(p.csv_path, sizeof p.csv_path, "%s", good);
    CHECK(road_model_create(&m, &p, 20.0, 0.0, 4.0, &err) == 0, "csv: %s", err.msg);
    if (m) {
        z = elevation(m, 0.5);
        CHECK_NEAR(z, 0.005, 1e-15, "csv interpolation 0.5 m");
        z = elevation(m, 1.75);
        CHECK_NEAR(z, -0.005, 1e-15, "csv interpolation 1.75 m");
        z = elevation(m, 2.5);
        CHECK_NEAR(z, -0.02, 1e-15, "csv row value 2.5 m");
        z = elevation(m, 4.0);
        CHECK_NEAR(z, 0.0, 1e-15, "csv last row");
        CHECK(road_elevation(m, 4.01, &z, &err) < 0, "csv read beyond the file accepted");
        road_model_free(m);
        m = NULL;
    }
    /* before the first row: flat at the first elevation; past the last: an error naming the file */
    CHECK(road_model_create(&m, &p, 20.0, -0.3, 6.0, &err) == 0, "csv with a lead-in: %s", err.msg);
    if (m) {
        z = elevation(m, -0.2);
        CHECK_NEAR(z, 0.0, 1e-15, "csv lead-in before the first row");
        CHECK(road_elevation(m, 5.0, &z, &err) < 0 && strstr(err.msg, "past its last row at 4 m"),
              "csv past its end: '%s'", err.msg);
        road_model_free(m);
        m = NULL;
    }

    snprintf(p.csv_path, sizeof p.csv_path, "%s", bad);
    err.msg[0] = '\0';
    CHECK(road_model_create(&m, &p, 20.0, 0.0, 3.0, &err) < 0 &&
          strstr(err.msg, "bad.csv:7:") && strstr(err.msg, "3.0 is not greater than the previous 3.5"),
          "non-increasing csv: '%s'", err.msg);
    snprintf(p.csv_path, sizeof p.csv_path, "%s", bad2);
    err.msg[0] = '\0';
    CHECK(road_model_create(&m, &p, 20.0, 0.0, 2.0, &err) < 0 && strstr(err.msg, "bad2.csv:3:"),
          "non-numeric csv: '%s'", err.msg);
    snprintf(p.csv_path, sizeof p.csv_path, "%s", one);
    err.msg[0] = '\0';
    CHECK(road_model_create(&m, &p, 20.0, 0.0, 0.0001, &err) < 0 && strstr(err.msg, "at least 2"),
          "one-row csv: '%s'", err.msg);
    snprintf(p.csv_path, sizeof p.csv_path, "%s/missing.csv", dir);
    err.msg[0] = '\0';
    CHECK(road_model_create(&m, &p, 20.0, 0.0, 1.0, &err) < 0 && strstr(err.msg, "missing.csv"),
          "missing csv: '%s'", err.msg);
    CHECK(m == NULL, "failed create left a model");

    remove(good);
    remove(bad);
    remove(bad2);
    remove(one);
    rmdir(dir);
}

/* Parameter validation names the scenario key. */
static void expect_reject(struct road_params *p, double x_min, double x_max, const char *key)
{
    struct road_model *m = NULL;
    struct ives_err err = {"", 0};
    int rc = road_model_create(&m, p, 40.0, x_min, x_max, &err);
    CHECK(rc < 0 && strstr(err.msg, key) != NULL, "expected rejection naming %s, got rc %d '%s'",
          key, rc, err.msg);
    road_model_free(m);
}

static void test_validation(void)
{
    struct road_params p;
    p = ives_test_defaults()->road;
    p.n_min_cpm = 0.0;
    expect_reject(&p, 0.0, 10.0, "road.n_min_cpm");
    p = ives_test_defaults()->road;
    p.n_min_cpm = NAN;
    expect_reject(&p, 0.0, 10.0, "road.n_min_cpm");
    p = ives_test_defaults()->road;
    p.n_max_cpm = 0.01;
    expect_reject(&p, 0.0, 10.0, "road.n_max_cpm");
    p = ives_test_defaults()->road;
    p.harmonics = 0;
    expect_reject(&p, 0.0, 10.0, "road.harmonics");
    p = ives_test_defaults()->road;
    p.dx_m = 0.0;
    expect_reject(&p, 0.0, 10.0, "road.dx_m");
    p = ives_test_defaults()->road;
    p.dx_m = 0.2;  /* 1/(2 * 2.83) = 0.177 m */
    expect_reject(&p, 0.0, 10.0, "road.dx_m");
    p = ives_test_defaults()->road;
    p.iso_class = 8;
    expect_reject(&p, 0.0, 10.0, "road.iso_class");
    p = ives_test_defaults()->road;
    p.window_back_m = -1.0;
    expect_reject(&p, 0.0, 10.0, "road.window_back_m");
    p = ives_test_defaults()->road;
    expect_reject(&p, 10.0, 10.0, "range");
    expect_reject(&p, 0.0, INFINITY, "x_max");
    p.profile = ROAD_PROFILE_BUMP;
    p.bump_length_m = 0.0;
    expect_reject(&p, 0.0, 10.0, "road.bump_length_m");
    p = ives_test_defaults()->road;
    p.profile = ROAD_PROFILE_CSV;
    expect_reject(&p, 0.0, 10.0, "road.csv_path");
    p.profile = 9;
    expect_reject(&p, 0.0, 10.0, "road.profile");
}

/* 5. The exchange window covers its range and reproduces the model. */
static void test_window(void)
{
    struct road_params p;
    p = ives_test_defaults()->road;
    struct road_model *m = NULL;
    struct ives_err err = {"", 0};
    CHECK(road_model_create(&m, &p, 40.0, 0.0, 130.0, &err) == 0, "create: %s", err.msg);
    if (!m)
        return;
    static struct ives_road_window w;
    double x = 50.0012, v = 40.0, look = 0.001;
    int rc = road_fill_window(m, x, v, look, 123456789, &w, &err);
    CHECK(rc == 0, "window: %s", err.msg);
    if (rc != 0)
        goto out_free_model;
    double lo = x - p.window_back_m, hi = x + v * look + p.window_ahead_m;
    double last = w.x0_m + (w.count - 1) * w.dx_m;
    CHECK(w.t_ns == 123456789, "t_ns %lld", (long long)w.t_ns);
    CHECK(w.dx_m == p.dx_m, "dx %g", w.dx_m);
    CHECK(w.x0_m <= lo && last >= hi, "window [%g, %g] does not cover [%g, %g]", w.x0_m, last, lo, hi);
    CHECK(w.x0_m + w.dx_m > lo && last - w.dx_m < hi, "window [%g, %g] larger than needed", w.x0_m, last);
    CHECK_NEAR(w.x0_m / w.dx_m, round(w.x0_m / w.dx_m), 1e-9, "window start on the global grid");

    /* Between samples the window is linear, the model cubic: both are within
     * their interpolation bounds of the true profile. */
    double d2, d3, d4;
    derivative_bounds(m, p.harmonics, &d2, &d3, &d4);
    double h = p.dx_m;
    double bound = h * h * d2 / 8.0 + catmull_rom_bound(h, d3, d4) + 1e-12;
    double worst = 0.0;
    for (int i = 0; i + 1 < w.count; i++) {
        for (int q = 1; q <= 3; q++) {
            double xq = w.x0_m + (i + 0.25 * q) * w.dx_m;
            double zw = 0.0, zm = 0.0;
            if (xq < 0.0)
                continue;
            CHECK(ives_road_window_elevation(&w, xq, &zw, &err) == 0, "window read: %s", err.msg);
            zm = elevation(m, xq);
            worst = worst_of(worst, fabs(zw - zm));
        }
        /* Sample i sits at the global grid point (x0/dx + i) dx. */
        double zg = elevation(m, (double)(llround(w.x0_m / w.dx_m) + i) * w.dx_m);
        CHECK(zg == w.z_m[i], "window sample %d differs from the model", i);
    }
    CHECK(worst <= bound, "window vs model: %.3g m > bound %.3g m", worst, bound);
    printf("window: %d samples, linear vs cubic max %.3g m (bound %.3g m)\n", w.count, worst, bound);

    err.msg[0] = '\0';
    CHECK(road_fill_window(m, x, 1e4, 1.0, 0, &w, &err) < 0 && strstr(err.msg, "samples"),
          "oversized window: '%s'", err.msg);
    CHECK(road_fill_window(m, NAN, v, look, 0, &w, &err) < 0, "NaN position accepted");
    CHECK(road_fill_window(m, x, INFINITY, look, 0, &w, &err) < 0, "infinite speed accepted");
    err.msg[0] = '\0';
    CHECK(road_fill_window(m, 129.9, v, look, 0, &w, &err) < 0 && strstr(err.msg, "outside"),
          "window beyond the road: '%s'", err.msg);
    /* Zero extents still give the two samples linear interpolation needs. */
    p.window_back_m = p.window_ahead_m = 0.0;
    struct road_model *m0 = NULL;
    CHECK(road_model_create(&m0, &p, 40.0, 0.0, 130.0, &err) == 0, "create: %s", err.msg);
    if (m0) {
        CHECK(road_fill_window(m0, 20.0, 0.0, 0.0, 0, &w, &err) == 0 && w.count >= 2,
              "zero window: count %d '%s'", w.count, err.msg);
        road_model_free(m0);
    }
out_free_model:
    road_model_free(m);
}

int main(void)
{
    test_iso_table();
    test_iso_psd();
    test_iso_direct_sum();
    test_seed();
    test_simple_profiles();
    test_validation();
    test_window();
    return ives_test_finish("road");
}
