/*
 * ives-model-facts: every figure of docs/model.md that neither a unit test nor
 * a run of ives-sim / ives-srm-sweep prints, computed from the models' public
 * functions with the scenario defaults (or a scenario file and its --set
 * overrides). One labelled line or small table per figure; the label names
 * the docs/model.md section it supports, e.g. "[road: band variance]".
 * Lines labelled "timing" are CPU or wall times of this machine.
 *
 *   road: ISO 8608 band variance (road_iso_band_variance), eq. 11 line
 *         spectrum against it (road_iso_harmonic), profile creation time
 *   srm:  UEMF stiffness k_u = 2 sum N_k cos^2 beta_k / l_g^2 of eq. 9
 *         (srm_step, ives_uemf_vertical), chopping period, peak current,
 *         step-size accuracy and cost, sizing (eqs. 1-7)
 *   tire: eq. 14 coefficients and their series accuracy, static deflection
 *         and stiffness split of eqs. 13-18, magic-formula peak, block cost
 *
 * A report, not a test: it checks nothing. Units are SI unless a column
 * says otherwise (mm, mH, us, ms). Exit status: 0 ok, 1 model failure,
 * 2 bad arguments.
 * Usage: ives-model-facts [SCENARIO.ini] [--set section.key=value ...]
 */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ives_args.h"
#include "ives_clock.h"
#include "ives_err.h"
#include "ives_scenario.h"
#include "plant_model.h"
#include "road_model.h"
#include "srm_model.h"
#include "tire_model.h"

#define FACTS_DEG (M_PI / 180.0)
#define FACTS_ISO_CLASSES 8

/* ---------------------------------------------------------------- helpers */

/* Process CPU time, s: the SRM cost is quoted as CPU per simulated second. */
static double facts_cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int facts_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Nearest-rank percentile of sorted[0..n-1], q in (0, 1]. */
static double facts_percentile(const double *sorted, int n, double q)
{
    int r = (int)ceil(q * n);
    if (r < 1)
        r = 1;
    return sorted[r > n ? n - 1 : r - 1];
}

/* ------------------------------------------------------------------- road */

static void facts_road_band(const struct road_params *p)
{
    static const char names[FACTS_ISO_CLASSES] = { 'A', 'B', 'C', 'D', 'E', 'F', 'G', 'H' };
    printf("[road: band variance] sigma over %g..%g cycle/m (road_iso_band_variance):\n",
           p->n_min_cpm, p->n_max_cpm);
    for (int c = 0; c < FACTS_ISO_CLASSES; c++)
        printf("  class %c  G_d(n0) = %6.0f e-6 m^3  sigma = %.4g mm\n", names[c],
               road_iso_gd0(c) * 1e6,
               1e3 * sqrt(road_iso_band_variance(c, p->n_min_cpm, p->n_max_cpm)));
    double var = road_iso_band_variance(p->iso_class, p->n_min_cpm, p->n_max_cpm);
    printf("[road: band variance] scenario class %c: sigma^2 = %.4e m^2, sigma = %.3f mm\n",
           names[p->iso_class], var, 1e3 * sqrt(var));
}

/* Eq. 11 puts G_d(n_k) dn into bin k: its line power sum a_k^2/2 against the
 * integral of G_d over the band. */
static int facts_road_harmonics(const struct road_params *scenario, double speed_mps,
                                struct ives_err *err)
{
    struct road_params p = *scenario;
    p.profile = ROAD_PROFILE_ISO;
    struct road_model *m = NULL;
    if (road_model_create(&m, &p, speed_mps, 0.0, 1.0, err) < 0)
        return -1;
    double sum = 0.0, a0 = 0.0;
    for (int k = 0; k < p.harmonics; k++) {
        double n, a, phi;
        if (road_iso_harmonic(m, k, &n, &a, &phi, err) < 0) {
            road_model_free(m);
            return -1;
        }
        sum += 0.5 * a * a;
        if (k == 0)
            a0 = a;
    }
    road_model_free(m);
    double var = road_iso_band_variance(p.iso_class, p.n_min_cpm, p.n_max_cpm);
    double dn = (p.n_max_cpm - p.n_min_cpm) / p.harmonics;
    double gap0 = road_iso_band_variance(p.iso_class, p.n_min_cpm, p.n_min_cpm + dn) - 0.5 * a0 * a0;
    printf("[road: harmonic sum] M = %d: sum a_k^2/2 = %.4e m^2 (sigma %.3f mm), %.2f %% below "
           "the integral %.4e m^2 (sigma %.3f mm); lowest bin: %.0f %% of the gap\n",
           p.harmonics, sum, 1e3 * sqrt(sum), 100.0 * (var - sum) / var, var, 1e3 * sqrt(var),
           100.0 * gap0 / (var - sum));
    return 0;
}

static int facts_road_create_timing(const struct road_params *scenario, double speed_mps,
                                    struct ives_err *err)
{
    const double x_max = 130.0;  /* the range test_road times */
    const int repeats = 15;
    struct road_params p = *scenario;
    p.profile = ROAD_PROFILE_ISO;
    double best = INFINITY;
    for (int r = 0; r < repeats; r++) {
        struct road_model *m = NULL;
        double t0 = ives_clock_s();
        if (road_model_create(&m, &p, speed_mps, 0.0, x_max, err) < 0)
            return -1;
        double t = ives_clock_s() - t0;
        road_model_free(m);
        if (t < best)
            best = t;
    }
    /* the grid covers the range plus 3 samples on each side */
    long samples = lround(floor(x_max / p.dx_m)) + 1 + 6;
    printf("[road: creation timing] M = %d, dx = %g m, 0..%g m (%ld samples): best of %d = "
           "%.1f ms wall (timing, machine-dependent)\n",
           p.harmonics, p.dx_m, x_max, samples, repeats, 1e3 * best);
    return 0;
}

/* -------------------------------------------------------------------- srm */

/*
 * The drive run through srm_step with the current reference held at i_ref:
 * the speed loop is made proportional with unit gain and sees a constant
 * speed error of i_ref m/s (the clamp at i_max does the rest), so the
 * drive itself is the one ives-sim steps.
 */
static int facts_srm_open(struct srm_model **m, const struct srm_params *p, double v_set_mps,
                          double i_ref_a, double *v_held_mps, struct ives_err *err)
{
    struct srm_params q = *p;
    q.speed_kp = 1.0;
    q.speed_ki = 0.0;
    *v_held_mps = v_set_mps - i_ref_a;
    return srm_model_create(m, &q, v_set_mps, 0, err);
}

/* Samples t_j = j dt_s, j = 0..n-1, of a run in blocks of block_ns. */
struct facts_srm_trace {
    double dt_s;
    int n;
    double *torque_nm;
    double (*radial_nm)[IVES_NPHASE];
    double peak_a;   /* srm_peak_current at the end */
    double cpu_s;    /* CPU time of the stepping */
};

static void facts_srm_trace_free(struct facts_srm_trace *tr)
{
    free(tr->torque_nm);
    free(tr->radial_nm);
    tr->torque_nm = NULL;
    tr->radial_nm = NULL;
}

static int facts_srm_trace_run(const struct srm_params *p, double omega, double v_set_mps,
                               double i_ref_a, double duration_s, int64_t block_ns,
                               int64_t sample_ns, struct facts_srm_trace *tr, struct ives_err *err)
{
    int64_t end_ns = (int64_t)llround(duration_s * 1e9 / (double)block_ns) * block_ns;
    int per_block = (int)(block_ns / sample_ns);
    memset(tr, 0, sizeof *tr);
    tr->dt_s = (double)sample_ns * 1e-9;
    tr->n = (int)(end_ns / sample_ns) + 1;
    tr->torque_nm = malloc((size_t)tr->n * sizeof *tr->torque_nm);
    tr->radial_nm = malloc((size_t)tr->n * sizeof *tr->radial_nm);
    struct ives_srm_block *blk = malloc(sizeof *blk);
    struct srm_model *m = NULL;
    double v_held;
    int rc = -1;
    if (!tr->torque_nm || !tr->radial_nm || !blk) {
        ives_err_set(err, "srm trace: out of memory for %d samples", tr->n);
        goto out_free_block;
    }
    if (facts_srm_open(&m, p, v_set_mps, i_ref_a, &v_held, err) < 0)
        goto out_free_block;
    double cpu0 = facts_cpu_s();
    for (int64_t t = 0; t < end_ns; t += block_ns) {
        if (srm_step(m, omega, v_held, t, t + block_ns, tr->dt_s, blk, err) < 0)
            goto out_free_model;
        /* sample 0 repeats the previous block's last one */
        int j0 = t == 0 ? 0 : 1, base = (int)(t / sample_ns);
        for (int j = j0; j <= per_block; j++) {
            tr->torque_nm[base + j] = blk->torque_nm[j];
            memcpy(tr->radial_nm[base + j], blk->radial_nm[j], sizeof tr->radial_nm[0]);
        }
    }
    tr->cpu_s = facts_cpu_s() - cpu0;
    tr->peak_a = srm_peak_current(m);
    rc = 0;
out_free_model:
    srm_model_free(m);
out_free_block:
    free(blk);
    if (rc < 0)
        facts_srm_trace_free(tr);
    return rc;
}

/* k_u of eq. 9 at eps = 0 and the mean N_k, over [t0, t1) of 100 us samples. */
static int facts_srm_uemf(const struct ives_scenario *s, double omega, int64_t block_ns,
                          int64_t sample_ns, struct ives_err *err)
{
    const double t0 = 0.1, t1 = 1.1;
    const double i_refs[2] = { s->srm.i_max_a, 10.0 };
    for (int r = 0; r < 2; r++) {
        struct facts_srm_trace tr;
        if (facts_srm_trace_run(&s->srm, omega, s->run.speed_mps, i_refs[r], t1, block_ns,
                                sample_ns, &tr, err) < 0)
            return -1;
        double sum_n = 0.0, sum_ku = 0.0, peak_ku = 0.0, sum_t = 0.0;
        int j0 = (int)lround(t0 / tr.dt_s), j1 = (int)lround(t1 / tr.dt_s), used = j1 - j0;
        for (int j = j0; j < j1; j++) {
            double fu, dfu;
            if (ives_uemf_vertical(tr.radial_nm[j], 0.0, s->srm.air_gap_m, &fu, &dfu, err) < 0) {
                facts_srm_trace_free(&tr);
                return -1;
            }
            for (int k = 0; k < IVES_NPHASE; k++)
                sum_n += tr.radial_nm[j][k];
            sum_ku += -dfu;
            if (-dfu > peak_ku)
                peak_ku = -dfu;
            sum_t += tr.torque_nm[j];
        }
        facts_srm_trace_free(&tr);
        double mean_ku = sum_ku / used;
        printf("[srm: UEMF magnitude] i_ref = %g A, omega = %.2f rad/s, %g-%g s of %g us "
               "samples: N_k mean %.3g N*m*rad per phase, k_u mean %.3g N/m, peak %.3g N/m, "
               "mean torque %.3g N*m\n",
               i_refs[r], omega, t0, t1, tr.dt_s * 1e6, sum_n / (IVES_NPHASE * used), mean_ku,
               peak_ku, sum_t / used);
        if (r == 0)
            printf("[srm: UEMF magnitude] k_b - mean k_u = %.3g N/m (k_b = %.3g N/m)\n",
                   s->plant.k_b - mean_ku, s->plant.k_b);
    }
    return 0;
}

/*
 * Chopping period within a dwell: the drive stepped one internal step per
 * srm_step call, the phase currents read after each; a chopper switch-off
 * is a current maximum inside the dwell, placed where the rising current
 * extrapolates to i_ref + band/2. The period is the time between successive
 * switch-offs of one phase in one dwell.
 */
static int facts_srm_chopping_run(const struct srm_params *p, double omega, double v_set_mps,
                                  double i_ref_a, double settle_s, double measure_s,
                                  double sample_s, struct ives_err *err)
{
    const int64_t step_ns = (int64_t)llround(p->dt_us * 1e3);
    const double h = (double)step_ns * 1e-9;
    const long n_steps = lround((settle_s + measure_s) / h);
    const long n_settle = lround(settle_s / h);
    double *periods = malloc((size_t)n_steps * sizeof *periods);
    struct ives_srm_block *blk = malloc(sizeof *blk);
    struct srm_model *m = NULL;
    double v_held;
    int rc = -1, n_periods = 0;
    if (!periods || !blk) {
        ives_err_set(err, "srm chopping: out of memory for %ld steps", n_steps);
        goto out_free_buffers;
    }
    if (facts_srm_open(&m, p, v_set_mps, i_ref_a, &v_held, err) < 0)
        goto out_free_buffers;
    double i_prev[IVES_NPHASE], i_prev2[IVES_NPHASE], last_off[IVES_NPHASE];
    bool dwell_prev[IVES_NPHASE];
    for (int k = 0; k < IVES_NPHASE; k++) {
        i_prev[k] = i_prev2[k] = 0.0;
        last_off[k] = NAN;
        dwell_prev[k] = false;
    }
    double thr = 0.0;
    for (long n = 0; n < n_steps; n++) {
        int64_t t_from = n * step_ns;
        if (srm_step(m, omega, v_held, t_from, t_from + step_ns, h, blk, err) < 0)
            goto out_free_model;
        thr = blk->i_ref_a + 0.5 * p->i_band_a;
        /* the model stands half a sample ahead of the block end */
        double t_now = (double)(t_from + step_ns) * 1e-9 + 0.5 * h;
        for (int k = 0; k < IVES_NPHASE; k++) {
            double i = srm_phase_current(m, k);
            double th = srm_phase_angle(omega * t_now, k) / FACTS_DEG;
            bool dwell = th >= p->theta_on_deg && th < p->theta_off_deg;
            bool peak = i_prev[k] > i_prev2[k] && i_prev[k] >= i;
            if (!dwell) {
                last_off[k] = NAN;
            } else if (peak && dwell_prev[k]) {
                double slope = (i_prev[k] - i_prev2[k]) / h;
                double dt = (thr - i_prev[k]) / slope;
                double t_off = t_now - h + (dt < 0.0 ? 0.0 : dt > h ? h : dt);
                if (!isnan(last_off[k]) && n >= n_settle)
                    periods[n_periods++] = t_off - last_off[k];
                last_off[k] = t_off;
            }
            i_prev2[k] = i_prev[k];
            i_prev[k] = i;
            dwell_prev[k] = dwell;
        }
    }
    if (n_periods == 0) {
        ives_err_set(err, "srm chopping: no chopping at i_ref = %g A, omega = %g rad/s", i_ref_a,
                     omega);
        goto out_free_model;
    }
    qsort(periods, (size_t)n_periods, sizeof *periods, facts_cmp_double);
    double median = facts_percentile(periods, n_periods, 0.5);
    /* the block average is a box filter of one sample: |sin(pi f T)/(pi f T)| */
    double x = M_PI * sample_s / median;
    printf("[srm: chopping frequency] i_ref = %g A (switch-off at %g A), omega = %.2f rad/s, "
           "%d periods over %g s: median %.0f us (%.2g kHz), 10th-90th percentile %.0f-%.0f us; "
           "%g us sample average at the median: sinc = %.2f\n",
           i_ref_a, thr, omega, n_periods, measure_s, 1e6 * median, 1e-3 / median,
           1e6 * facts_percentile(periods, n_periods, 0.1),
           1e6 * facts_percentile(periods, n_periods, 0.9), 1e6 * sample_s, fabs(sin(x) / x));
    rc = 0;
out_free_model:
    srm_model_free(m);
out_free_buffers:
    free(blk);
    free(periods);
    return rc;
}

static int facts_srm_chopping(const struct ives_scenario *s, double omega, int64_t sample_ns,
                              struct ives_err *err)
{
    const double i_refs[2] = { s->srm.i_max_a, 10.0 };
    for (int r = 0; r < 2; r++) {
        if (facts_srm_chopping_run(&s->srm, omega, s->run.speed_mps, i_refs[r], 0.01, 0.1,
                                   (double)sample_ns * 1e-9, err) < 0)
            return -1;
    }
    return 0;
}

static int facts_srm_peak_current(const struct ives_scenario *s, double omega, int64_t block_ns,
                                  int64_t sample_ns, struct ives_err *err)
{
    const double dts_us[2] = { s->srm.dt_us, 2.0 };
    for (int d = 0; d < 2; d++) {
        struct srm_params p = s->srm;
        p.dt_us = dts_us[d];
        struct facts_srm_trace tr;
        if (facts_srm_trace_run(&p, omega, s->run.speed_mps, p.i_max_a, 0.1, block_ns, sample_ns,
                                &tr, err) < 0)
            return -1;
        facts_srm_trace_free(&tr);
        printf("[srm: peak current] dt = %g us, i_ref = i_max = %g A, band %g A, 0.1 s of srm_step: "
               "peak %.4f A\n", p.dt_us, p.i_max_a, p.i_band_a, tr.peak_a);
    }
    return 0;
}

/*
 * Accuracy of the internal step against a 0.25 us reference: T_mean, T_std
 * over 10 revolutions (srm_torque_stats), the rms error of the 100 us
 * torque samples over 0.1 s (srm_step), and for some steps the CPU time per
 * simulated second, best of 3 runs of 5 s.
 */
static int facts_srm_accuracy(const struct ives_scenario *s, double omega, int64_t block_ns,
                              int64_t sample_ns, struct ives_err *err)
{
    static const struct {
        double dt_us;
        int timed;
    } rows[] = { { 0.25, 0 }, { 1.0, 0 }, { 2.0, 1 }, { 4.0, 0 }, { 5.0, 1 }, { 10.0, 1 } };
    const int n_rows = (int)(sizeof rows / sizeof rows[0]);
    const int revs = 10, cpu_repeats = 3;
    const double sample_s = 0.1, cpu_s = 5.0;
    struct facts_srm_trace ref;
    double ref_mean = 0.0, mean_default = NAN, cpu_default = NAN, cpu_2us = NAN;
    int rc = -1;
    memset(&ref, 0, sizeof ref);
    printf("[srm: step accuracy] omega = %.2f rad/s, (%g, %g) deg, i_ref = i_max; T over %d "
           "revolutions, sample error over %g s of %g us samples against dt = %g us:\n",
           omega, s->srm.theta_on_deg, s->srm.theta_off_deg, revs, sample_s,
           (double)sample_ns * 1e-3, rows[0].dt_us);
    printf("  dt_us   T_mean (N*m)  T_std (N*m)  sample rms error (N*m, relative)  CPU per simulated s (timing)\n");
    for (int r = 0; r < n_rows; r++) {
        struct srm_params p = s->srm;
        p.dt_us = rows[r].dt_us;
        double mean, sd;
        if (srm_torque_stats(&p, omega, p.theta_on_deg, p.theta_off_deg, revs, &mean, &sd, err) < 0)
            goto out_free_ref;
        struct facts_srm_trace tr;
        if (facts_srm_trace_run(&p, omega, s->run.speed_mps, p.i_max_a, sample_s, block_ns,
                                sample_ns, &tr, err) < 0)
            goto out_free_ref;
        printf("  %5g   %12.5f  %11.5f  ", p.dt_us, mean, sd);
        if (r == 0) {
            ref = tr;
            ref_mean = mean;
            printf("%-33s", "reference");
        } else {
            double sq = 0.0;
            for (int j = 0; j < tr.n; j++)
                sq += (tr.torque_nm[j] - ref.torque_nm[j]) * (tr.torque_nm[j] - ref.torque_nm[j]);
            double rms = sqrt(sq / tr.n);
            facts_srm_trace_free(&tr);
            printf("%.2e (%.1e)%18s", rms, rms / ref_mean, "");
        }
        if (rows[r].timed) {
            double best = INFINITY;
            for (int k = 0; k < cpu_repeats; k++) {
                struct facts_srm_trace run;
                if (facts_srm_trace_run(&p, omega, s->run.speed_mps, p.i_max_a, cpu_s, block_ns,
                                        sample_ns, &run, err) < 0)
                    goto out_free_ref;
                facts_srm_trace_free(&run);
                if (run.cpu_s < best)
                    best = run.cpu_s;
            }
            printf("  %.1f ms (best of %d x %g s)", 1e3 * best / cpu_s, cpu_repeats, cpu_s);
            if (p.dt_us == s->srm.dt_us)
                cpu_default = best;
            if (p.dt_us == 2.0)
                cpu_2us = best;
        }
        if (p.dt_us == s->srm.dt_us)
            mean_default = mean;
        printf("\n");
    }
    printf("[srm: step accuracy] scenario dt = %g us: T_mean %.2g relative from the reference; "
           "CPU %.0f %% of dt = 2 us (timing)\n", s->srm.dt_us,
           fabs(mean_default - ref_mean) / ref_mean, 100.0 * cpu_default / cpu_2us);
    rc = 0;
out_free_ref:
    facts_srm_trace_free(&ref);
    return rc;
}

/* W'(theta, i) = int_0^i psi di (eq. 6), Simpson over 200 intervals. */
static double facts_srm_coenergy(const struct srm_params *p, double theta, double i_a)
{
    const int n = 200;
    double h = i_a / n, sum = srm_flux(p, theta, 0.0) + srm_flux(p, theta, i_a);
    for (int j = 1; j < n; j++)
        sum += (j % 2 ? 4.0 : 2.0) * srm_flux(p, theta, j * h);
    return sum * h / 3.0;
}

/* Self-consistency of the chosen motor (docs/model.md, Sizing). */
static int facts_srm_sizing(const struct ives_scenario *s, double omega, struct ives_err *err)
{
    const struct srm_params *p = &s->srm;
    const double aligned = 30.0 * FACTS_DEG, midway = 15.0 * FACTS_DEG;
    const double i = p->i_max_a;
    const int strokes = SRM_NR * IVES_NPHASE;  /* per revolution */
    double lu = srm_inductance(p, 0.0, 0.0);
    double la_min = INFINITY, i_la_min = 0.0;
    for (int j = 0; j <= 100000; j++) {
        double ij = 4.0 * i * j / 100000;
        double la = srm_inductance(p, aligned, ij);
        if (la < la_min) {
            la_min = la;
            i_la_min = ij;
        }
    }
    printf("[srm: sizing] L_a(%g A) = %.1f mH, L_a(0) = %.1f mH, min L_a over 0..%g A = %.1f mH "
           "at %.1f A; L_m(%g A) = %.1f mH; L_u = %.1f mH, L_a(0)/L_u = %.1f\n",
           i, 1e3 * srm_inductance(p, aligned, i), 1e3 * srm_inductance(p, aligned, 0.0), 4.0 * i,
           1e3 * la_min, i_la_min, i, 1e3 * srm_inductance(p, midway, i), 1e3 * lu,
           srm_inductance(p, aligned, 0.0) / lu);
    double stroke_j = 0.5 * (srm_inductance(p, aligned, i) - lu) * i * i;
    double dw = facts_srm_coenergy(p, aligned, i) - facts_srm_coenergy(p, 0.0, i);
    printf("[srm: sizing] at %g A: psi_a = %.3f Wb, psi_u = %.3f Wb; 1/2 (L_a - L_u) i^2 = %.2f J "
           "(%.1f N*m at %d strokes/rev); W'_a - W'_u = %.2f J (%.1f N*m)\n",
           i, srm_flux(p, aligned, i), srm_flux(p, 0.0, i), stroke_j,
           stroke_j * strokes / (2.0 * M_PI), strokes, dw, dw * strokes / (2.0 * M_PI));
    const double omegas[4] = { omega, 100.0, 150.0, 200.0 };
    double t_run = 0.0;
    for (int k = 0; k < 4; k++) {
        double mean, sd;
        if (srm_torque_stats(p, omegas[k], p->theta_on_deg, p->theta_off_deg, 10, &mean, &sd, err) < 0)
            return -1;
        if (k == 0)
            t_run = mean;
        printf("[srm: sizing] mean torque at (%g, %g) deg, omega = %.2f rad/s, 10 revolutions: "
               "%.1f N*m, %.1f kW\n", p->theta_on_deg, p->theta_off_deg, omegas[k], mean,
               1e-3 * mean * omegas[k]);
    }
    double emf = 0.0, t_peak = 0.0, th_peak = 0.0;
    for (int j = 0; j <= 60000; j++) {
        double th = 60.0 * FACTS_DEG * j / 60000;
        double e = omega * srm_dflux_dtheta(p, th, i);
        double t = srm_phase_torque(p, th, i);
        if (e > emf)
            emf = e;
        if (t > t_peak) {
            t_peak = t;
            th_peak = th;
        }
    }
    double rise_s = lu * i / p->v_dc_v;
    double copper_w = IVES_NPHASE * p->r_phase_ohm * i * i * 0.5;
    printf("[srm: sizing] peak back-EMF omega dpsi/dtheta at %g A, %.2f rad/s: %.0f V "
           "(V_dc = %g V); rise 0 -> %g A at L_u: %.0f us, %.1f deg\n",
           i, omega, emf, p->v_dc_v, i, 1e6 * rise_s, omega * rise_s / FACTS_DEG);
    printf("[srm: sizing] peak single-phase torque at %g A: %.1f N*m at %.1f deg; copper loss "
           "4 x R i^2 x 1/2 = %.2f kW, %.0f %% of %.1f kW\n",
           i, t_peak, th_peak / FACTS_DEG, 1e-3 * copper_w, 100.0 * copper_w / (t_run * omega),
           1e-3 * t_run * omega);
    return 0;
}

/* ------------------------------------------------------------------- tire */

/* Eq. 14: printed q_Fzr2, the coefficients used, and how well the cubic in
 * series with k_t reproduces a rho_tot + b rho_tot^2. */
static void facts_tire_rrm(const struct ives_scenario *s, double omega_run)
{
    const struct tire_params *p = &s->tire;
    const double k = s->plant.k_t;
    double q[3];
    tire_rrm_coefficients(p, k, 0.0, q);
    double den = k - p->q_fz1;
    double printed_q2 = k * k * (p->q_fz2 + q[0] * p->q_fz2) / (den * den);
    printf("[tire: printed q_Fzr2] k_t k_t (q_Fz2 + q_Fzr1 q_Fz2) / (k_t - q_Fz1)^2 = %.2g N/m^2 at "
           "omega = 0: %.2g N at rho = 1 cm\n", printed_q2, printed_q2 * 1e-4);
    const double omegas[2] = { 0.0, omega_run };
    for (int o = 0; o < 2; o++) {
        tire_rrm_coefficients(p, k, omegas[o], q);
        printf("[tire: eq. 14 values] omega = %.2f rad/s: q_Fzr1 = %.4e N/m, q_Fzr2 = %.4e N/m^2, "
               "q_Fzr3 = %.4e N/m^3\n", omegas[o], q[0], q[1], q[2]);
    }
    const double check_omegas[2] = { 0.0, 150.0 };
    const double rhos_mm[6] = { 0.5, 1.0, 2.0, 4.0, 10.0, 14.0 };
    printf("[tire: cubic accuracy] |F_cubic - (a rho_tot + b rho_tot^2)| / F_cubic, rho_tot = rho + "
           "F_cubic/k_t:\n");
    for (int o = 0; o < 2; o++) {
        double om = check_omegas[o], sc = 1.0 + p->q_v2 * fabs(om);
        double a = p->q_fz1 * sc, b = p->q_fz2 * sc, mismatch_n[6];
        tire_rrm_coefficients(p, k, om, q);
        printf("  omega = %5.1f rad/s:", om);
        for (int r = 0; r < 6; r++) {
            double rho = 1e-3 * rhos_mm[r];
            double f = ((q[2] * rho + q[1]) * rho + q[0]) * rho;
            double rt = rho + f / k;
            mismatch_n[r] = fabs(f - (a * rt + b * rt * rt));
            printf(" %g mm %.2g;", rhos_mm[r], mismatch_n[r] / f);
        }
        /* a fourth-order remainder: each halving of rho divides the mismatch (N) by 16 */
        printf(" halving 4 -> 2 -> 1 -> 0.5 mm divides the mismatch by");
        for (int r = 3; r > 0; r--)
            printf(" %.2f", mismatch_n[r] / mismatch_n[r - 1]);
        printf("\n");
    }
}

static struct ives_road_window *facts_flat_window(double x0_m, double dx_m, double x1_m)
{
    struct ives_road_window *w = calloc(1, sizeof *w);
    if (!w)
        return NULL;
    w->x0_m = x0_m;
    w->dx_m = dx_m;
    w->count = (int)lround((x1_m - x0_m) / dx_m) + 1;
    if (w->count > IVES_ROAD_WINDOW_MAX)
        w->count = IVES_ROAD_WINDOW_MAX;
    return w;
}

static int facts_tire_create(struct tire_model **m, const struct ives_scenario *s, int kind,
                             double omega0, struct ives_err *err)
{
    struct tire_params p = s->tire;
    p.model = kind;
    return tire_model_create(m, &p, s->plant.k_t, s->wheel.r_t, ives_static_load(s, PLANT_DVAS),
                             omega0, err);
}

/* Smallest z_t (m), by bisection on a flat road, at which at most
 * elements_left radial elements touch, or (elements_left < 0) F_tzc = 0. */
static int facts_tire_liftoff(const struct tire_model *m, const struct ives_road_window *flat,
                              double omega, double v, int elements_left, double *z_out,
                              struct ives_err *err)
{
    double lo = 0.0, hi = 0.2;
    for (int it = 0; it < 80; it++) {
        double mid = 0.5 * (lo + hi);
        struct tire_contact_input in = { 0.0, mid, 0.0, v, omega };
        struct tire_force_parts parts;
        if (tire_vertical_force_parts(m, &in, flat, &parts, err) < 0)
            return -1;
        bool lost = elements_left < 0 ? parts.fzc_n <= 0.0 : parts.elements_in_contact <= elements_left;
        if (lost)
            hi = mid;
        else
            lo = mid;
    }
    *z_out = hi;
    return 0;
}

/* Static deflection and stiffness split of eqs. 13-18 on a flat road at z_t = 0. */
static int facts_tire_static(const struct ives_scenario *s, double omega_run, struct ives_err *err)
{
    static const struct {
        int kind;
        const char *name;
        double omega_frac;  /* of the run's wheel speed */
    } rows[] = { { TIRE_SPRING, "spring", 0.0 }, { TIRE_RRM, "rrm", 0.0 }, { TIRE_RRM, "rrm", 1.0 },
                 { TIRE_FCT, "fct", 0.0 }, { TIRE_FCT, "fct", 0.5 }, { TIRE_FCT, "fct", 1.0 } };
    const double r_t = s->wheel.r_t, load = ives_static_load(s, PLANT_DVAS);
    struct ives_road_window *flat = facts_flat_window(-0.5, s->road.dx_m, 0.5);
    int rc = -1;
    if (!flat)
        return ives_err_set(err, "tire static: out of memory for the road window");
    printf("[tire: static deflection] W = %.2f N, k_t = %g N/m, R_t = %g m; flat road, z_t = 0:\n",
           load, s->plant.k_t, r_t);
    printf("  model   omega0   rho0 (mm)  rho (mm)  F_tzc (N)  F_tzp (N, %% of W)  -dF_tzc/dz  -dF_tzp/dz  FRM share of stiffness\n");
    double k_contact_rest = 0.0, rho0_rest = 0.0;
    for (size_t r = 0; r < sizeof rows / sizeof rows[0]; r++) {
        double om = rows[r].omega_frac * omega_run;
        struct tire_model *m = NULL;
        if (facts_tire_create(&m, s, rows[r].kind, om, err) < 0)
            goto out_free_window;
        struct tire_contact_input in = { 0.0, 0.0, 0.0, om * r_t, om };
        struct tire_force_parts pt;
        if (tire_vertical_force_parts(m, &in, flat, &pt, err) < 0) {
            tire_model_free(m);
            goto out_free_window;
        }
        double kc = 0.0 - pt.dfzc_dz, kp = 0.0 - pt.dfzp_dz;  /* no -0 for absent parts */
        printf("  %-6s  %6.2f   %8.3f  %8.3f  %9.1f  %6.1f (%4.1f %%)   %10.4e  %10.4e  %.1f %%\n",
               rows[r].name, om, 1e3 * tire_static_deflection(m), 1e3 * pt.rho_m, pt.fzc_n,
               pt.fzp_n, 100.0 * pt.fzp_n / load, kc, kp, 100.0 * kp / (kc + kp));
        if (rows[r].kind == TIRE_FCT && (rows[r].omega_frac == 0.0 || rows[r].omega_frac == 1.0)) {
            /* eq. 16 at rest: gamma_i = R_t - (R_t - rho0)/cos(alpha_i), midpoint angles */
            double rho0 = tire_static_deflection(m);
            double alpha_c = asin(s->tire.sigma_c_m / r_t);
            double a_out = -alpha_c + alpha_c / s->tire.n_tr;
            double a_mid = -alpha_c + (2 * (s->tire.n_tr / 2) + 1) * alpha_c / s->tire.n_tr;
            double z_out, z_mid, z_rrm;
            if (facts_tire_liftoff(m, flat, om, om * r_t, s->tire.n_tr - 1, &z_out, err) < 0
                || facts_tire_liftoff(m, flat, om, om * r_t, 0, &z_mid, err) < 0
                || facts_tire_liftoff(m, flat, om, om * r_t, -1, &z_rrm, err) < 0) {
                tire_model_free(m);
                goto out_free_window;
            }
            printf("          element deflections %.2f (outermost) to %.2f mm (central); lift-off "
                   "at z_t = %.2f mm (outermost), %.2f mm (central), %.2f mm (RRM)\n",
                   1e3 * (r_t - (r_t - rho0) / cos(a_out)), 1e3 * (r_t - (r_t - rho0) / cos(a_mid)),
                   1e3 * z_out, 1e3 * z_mid, 1e3 * z_rrm);
            if (rows[r].omega_frac == 0.0) {
                k_contact_rest = kc + kp;
                rho0_rest = rho0;
            }
        }
        tire_model_free(m);
    }
    double k_t = s->plant.k_t;
    printf("[tire: static deflection] fct at rest in series with k_t: %.3e N/m; W/k_t = %.2f mm, "
           "total static deflection %.1f mm\n",
           k_t * k_contact_rest / (k_t + k_contact_rest), 1e3 * load / k_t,
           1e3 * (rho0_rest + load / k_t));
    rc = 0;
out_free_window:
    free(flat);
    return rc;
}

/* The peak of mu(k) is where dmu/dk changes sign (bisection on (0, 1)). */
static void facts_tire_mf(const struct tire_params *p)
{
    double lo = 1e-6, hi = 1.0, d;
    for (int it = 0; it < 100; it++) {
        double mid = 0.5 * (lo + hi);
        tire_mf_mu(p, mid, &d);
        if (d > 0.0)
            lo = mid;
        else
            hi = mid;
    }
    printf("[tire: magic formula peak] B, C, D, E = %g, %g, %g, %g: mu = %.4f at k = %.3f; "
           "dmu/dk(0) = %g\n", p->mf_b, p->mf_c, p->mf_d, p->mf_e, tire_mf_mu(p, lo, NULL), lo,
           (tire_mf_mu(p, 1e-7, NULL) - tire_mf_mu(p, -1e-7, NULL)) / 2e-7);
}

/* Best of `repeats` x `calls` tire_compute_block calls (count = 11, flat
 * window) and tire_model_create calls, wall time per call. */
static int facts_tire_timing(const struct ives_scenario *s, double omega_run, struct ives_err *err)
{
    static const struct {
        int kind;
        const char *name;
    } kinds[] = { { TIRE_SPRING, "spring" }, { TIRE_RRM, "rrm" }, { TIRE_FCT, "fct" } };
    const int repeats = 5, calls = 50000, count = 11;
    const double dt_s = (double)ives_substep_ns(s) * 1e-9;
    struct ives_road_window *flat = facts_flat_window(-0.5, s->road.dx_m, 0.5);
    struct ives_tire_block *blk = malloc(sizeof *blk);
    int rc = -1;
    if (!flat || !blk) {
        ives_err_set(err, "tire timing: out of memory");
        goto out_free_buffers;
    }
    struct ives_plant_state ref;
    memset(&ref, 0, sizeof ref);
    ref.v_mps = s->run.speed_mps;
    ref.omega_radps = omega_run;
    for (size_t k = 0; k < sizeof kinds / sizeof kinds[0]; k++) {
        double best_block = INFINITY, best_create = INFINITY;
        struct tire_model *m = NULL;
        for (int r = 0; r < repeats; r++) {
            double t0 = ives_clock_s();
            for (int c = 0; c < calls; c++) {
                tire_model_free(m);
                m = NULL;
                if (facts_tire_create(&m, s, kinds[k].kind, omega_run, err) < 0)
                    goto out_free_buffers;
            }
            double t1 = ives_clock_s();
            for (int c = 0; c < calls; c++) {
                if (tire_compute_block(m, &ref, flat, 0, dt_s, count, blk, err) < 0) {
                    tire_model_free(m);
                    goto out_free_buffers;
                }
            }
            double t2 = ives_clock_s();
            best_create = fmin(best_create, (t1 - t0) / calls);
            best_block = fmin(best_block, (t2 - t1) / calls);
        }
        tire_model_free(m);
        printf("[tire: cost timing] %-6s tire_compute_block (count %d, flat window, %g m/s) %.2f us, "
               "tire_model_create %.2f us per call, best of %d x %d (timing, machine-dependent)\n",
               kinds[k].name, count, ref.v_mps, 1e6 * best_block, 1e6 * best_create, repeats,
               calls);
    }
    rc = 0;
out_free_buffers:
    free(blk);
    free(flat);
    return rc;
}

/* ------------------------------------------------------------------- main */

static void facts_usage(FILE *f)
{
    fprintf(f, "usage: ives-model-facts [SCENARIO.ini] [--set section.key=value ...]\n"
               "  prints every figure of docs/model.md that the tests and runs do not,\n"
               "  from the scenario defaults when no file is given\n");
}

int main(int argc, char **argv)
{
    struct ives_args args;
    int rc = ives_args_main(&args, argc, argv, "ives-model-facts", false, NULL, NULL, facts_usage);
    if (rc >= 0)
        return rc;
    struct ives_err err = {{0}, 0};
    struct ives_scenario s;
    const char *path = args.scenario;
    if (ives_args_load_scenario(&args, &s, &err) < 0) {
        fprintf(stderr, "ives-model-facts: %s\n", err.msg);
        return 1;
    }
    const double omega = s.run.speed_mps / s.wheel.r_t;
    const int64_t sample_ns = ives_substep_ns(&s);
    const int64_t srm_block_ns = ives_exchange_ns(&s) * s.srm_period_steps;
    printf("# ives-model-facts: scenario %s; speed %g m/s, omega = %.2f rad/s; SRM blocks of "
           "%g ms, samples %g us\n", path ? path : "(defaults)", s.run.speed_mps, omega,
           (double)srm_block_ns * 1e-6, (double)sample_ns * 1e-3);
    rc = 1;
    facts_road_band(&s.road);
    if (facts_road_harmonics(&s.road, s.run.speed_mps, &err) < 0
        || facts_road_create_timing(&s.road, s.run.speed_mps, &err) < 0
        || facts_srm_uemf(&s, omega, srm_block_ns, sample_ns, &err) < 0
        || facts_srm_chopping(&s, omega, sample_ns, &err) < 0
        || facts_srm_peak_current(&s, omega, srm_block_ns, sample_ns, &err) < 0
        || facts_srm_accuracy(&s, omega, srm_block_ns, sample_ns, &err) < 0
        || facts_srm_sizing(&s, omega, &err) < 0)
        goto out_report;
    facts_tire_rrm(&s, omega);
    if (facts_tire_static(&s, omega, &err) < 0)
        goto out_report;
    facts_tire_mf(&s.tire);
    if (facts_tire_timing(&s, omega, &err) < 0)
        goto out_report;
    rc = 0;
out_report:
    if (rc)
        fprintf(stderr, "ives-model-facts: %s\n", err.msg);
    ives_scenario_free(&s);
    return rc;
}
