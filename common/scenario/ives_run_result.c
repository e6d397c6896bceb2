/*
 * ives_run_result: one run's records, streamed (ives_run_result.h): the CSV
 * time series, the RMS values over the window, and the window's FFTW
 * amplitude spectrum. Units: SI.
 */
#include "ives_run_result.h"

#include <errno.h>
#include <pthread.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <fftw3.h>

#include "ives_array.h"
#include "ives_file.h"

void ives_run_result_stem(const struct ives_run_result *r, char *buf, size_t len)
{
    snprintf(buf, len, "case%d_tau%gms_uemf%s", r->spec.case_no, r->spec.tau_ms,
             r->spec.uemf ? "on" : "off");
}

/* dir/<stem><suffix> into buf; fails when it does not fit. */
static int result_path(const struct ives_run_result *r, const char *suffix, char *buf, size_t len,
                       struct ives_err *err)
{
    char stem[128];
    ives_run_result_stem(r, stem, sizeof stem);
    int n = snprintf(buf, len, "%s/%s%s", r->dir, stem, suffix);
    if (n < 0 || (size_t)n >= len)
        return ives_err_set(err, "%s/%s%s: path is too long", r->dir, stem, suffix);
    return 0;
}

int ives_run_result_begin(struct ives_run_result *res, const struct ives_scenario *s,
                          const struct ives_run_spec *spec, const char *controller, const char *dir,
                          struct ives_err *err)
{
    memset(res, 0, sizeof *res);
    res->spec = *spec;
    snprintf(res->controller, sizeof res->controller, "%s", controller ? controller : "none");
    res->substep_s = s->run.substep_us * 1e-6;
    /* half a sample of slack so both window ends are included exactly */
    double slack = 0.5 * res->substep_s;
    res->window_lo_s = s->run.rms_start_s - slack;
    res->window_hi_s = s->run.rms_end_s + slack;
    res->t_last_s = -INFINITY;
    res->u_max_n = s->controller.u_max_n;
    ives_wk_init(&res->wk, res->substep_s);
    double expected = floor((s->run.rms_end_s - s->run.rms_start_s) / res->substep_s + 0.5) + 1.0;
    res->segment = expected > IVES_SPECTRUM_SEGMENT ? IVES_SPECTRUM_SEGMENT : 0;
    if (!dir)
        return 0;
    if (strlen(dir) >= sizeof res->dir)
        return ives_err_set(err, "%s: path is too long", dir);
    memcpy(res->dir, dir, strlen(dir) + 1);
    char path[CFG_PATH_MAX + 160];
    if (result_path(res, ".csv", path, sizeof path, err) < 0)
        return -1;
    res->csv = fopen(path, "w");
    if (!res->csv)
        return ives_err_set(err, "%s: cannot write: %s", path, strerror(errno));
    fprintf(res->csv, "t_s,sma_mps2,rs_m,td_m,ecc_m,u_n,ftz_n,fu_n,fx_n,torque_nm,omega_radps,v_mps,zr_m\n");
    return 0;
}

static int result_amplitude_spectrum(const double *y, int n, double *amp, struct ives_err *err);

/* A full segment's spectra, added to the sums of squared amplitudes. */
static int result_segment_done(struct ives_run_result *res, struct ives_err *err)
{
    const size_t nf = res->segment / 2 + 1;
    if (!res->seg_power) {
        res->seg_power = calloc(2 * nf, sizeof *res->seg_power);
        if (!res->seg_power)
            return ives_err_set(err, "out of memory");
    }
    double *amp = malloc(sizeof *amp * nf);
    if (!amp)
        return ives_err_set(err, "out of memory");
    int rc = 0;
    const double *y[2] = {res->win_sma, res->win_ecc};
    for (int c = 0; c < 2 && rc == 0; c++) {
        rc = result_amplitude_spectrum(y[c], (int)res->segment, amp, err);
        for (size_t k = 0; rc == 0 && k < nf; k++)
            res->seg_power[c * nf + k] += amp[k] * amp[k];
    }
    free(amp);
    res->n_segments++;
    res->win_fill = 0;
    return rc;
}

/* One record into the window: its squares, and its SMA and ECC kept. */
static int result_window_take(struct ives_run_result *res, const struct ives_plant_record *r, double sma_wk,
                              struct ives_err *err)
{
    if (res->dir[0]) {
        size_t cap = res->win_cap;
        double *a = ives_array_reserve(res->win_sma, &cap, res->win_fill + 1, sizeof *a, 4096);
        if (!a)
            return ives_err_set(err, "out of memory");
        res->win_sma = a;
        cap = res->win_cap;
        double *b = ives_array_reserve(res->win_ecc, &cap, res->win_fill + 1, sizeof *b, 4096);
        if (!b)
            return ives_err_set(err, "out of memory");
        res->win_ecc = b;
        res->win_cap = cap;
        res->win_sma[res->win_fill] = r->sma;
        res->win_ecc[res->win_fill] = r->ecc;
        res->win_fill++;
        if (res->segment && res->win_fill == res->segment && result_segment_done(res, err) < 0)
            return -1;
    }
    res->sum_sq[0] += r->sma * r->sma;
    res->sum_sq[1] += r->ecc * r->ecc;
    res->sum_sq[2] += r->rs * r->rs;
    res->sum_sq[3] += r->td * r->td;
    res->sum_sq[4] += sma_wk * sma_wk;
    res->u_max_abs = fmax(res->u_max_abs, fabs(r->u_n));
    res->n_window++;
    return 0;
}

int ives_run_result_append(struct ives_run_result *res, const struct ives_plant_record *rec, size_t n,
                           struct ives_err *err)
{
    for (size_t i = 0; i < n; i++) {
        const struct ives_plant_record *p = &rec[i];
        if (!(p->t_s > res->t_last_s))
            return ives_err_set(err, "run of case %d: record at t = %.6f s after one at %.6f s: records "
                                "must come in time order", res->spec.case_no, p->t_s, res->t_last_s);
        res->t_last_s = p->t_s;
        if (res->csv)
            fprintf(res->csv, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", p->t_s,
                    p->sma, p->rs, p->td, p->ecc, p->u_n, p->ftz_n, p->fu_n, p->fx_n, p->torque_nm,
                    p->omega_radps, p->v_mps, p->zr_m);
        /* the weighting filter runs from the start, so that it has settled by the window */
        double sma_wk = ives_wk_step(&res->wk, p->sma);
        if (p->t_s >= res->window_lo_s && p->t_s <= res->window_hi_s &&
            result_window_take(res, p, sma_wk, err) < 0)
            return -1;
        /* saturated: at the limit to within the controller's rounding */
        if (fabs(p->u_n) >= res->u_max_n * (1.0 - 1e-9))
            res->n_saturated++;
        res->peak.rs = fmax(res->peak.rs, fabs(p->rs));
        res->peak.td = fmax(res->peak.td, fabs(p->td));
        res->peak.u = fmax(res->peak.u, fabs(p->u_n));
        res->n_rec++;
    }
    return 0;
}

void ives_run_result_actuation(struct ives_run_result *res, const struct ives_actuation *a)
{
    /* the samples of one writer come in order; a late copy must not go back */
    if (a->applied > res->commands_applied)
        res->commands_applied = a->applied;
    if (a->clamped > res->commands_clamped)
        res->commands_clamped = a->clamped;
    struct ives_rt_result *rt = res->rt;
    if (rt && a->stale > rt->commands_stale)
        rt->commands_stale = a->stale;
    if (!rt || a->outages < rt->outages || a->outages == 0)
        return;
    if (a->outages > rt->outages) {
        /* one that began and ended between two states the recorder lost is
         * counted, not kept; past the first ones, the last slot follows the
         * latest, which may last to the end */
        rt->outages = a->outages;
        if (rt->n_windows < IVES_RT_OUTAGES_MAX)
            rt->n_windows++;
    }
    rt->window[rt->n_windows - 1] = (struct ives_rt_outage){
        .start_s = a->outage_start_ns * 1e-9, .end_s = a->outage_end_ns < 0 ? -1.0 : a->outage_end_ns * 1e-9};
    rt->passive_s = a->passive_ns * 1e-9;
}

static pthread_mutex_t result_fftw_planner = PTHREAD_MUTEX_INITIALIZER;

/* One-sided amplitude spectrum of y (n samples) with FFTW into amp[0..n/2],
 * after removing the mean: a sine of amplitude A shows as A at its bin. */
static int result_amplitude_spectrum(const double *y, int n, double *amp, struct ives_err *err)
{
    double *in = fftw_malloc(sizeof(double) * (size_t)n);
    fftw_complex *outc = fftw_malloc(sizeof(fftw_complex) * (size_t)(n / 2 + 1));
    if (!in || !outc) {
        fftw_free(in);
        fftw_free(outc);
        return ives_err_set(err, "spectrum: out of memory");
    }
    double mean = 0.0;
    for (int i = 0; i < n; i++)
        mean += y[i];
    mean /= n;
    for (int i = 0; i < n; i++)
        in[i] = y[i] - mean;
    /* FFTW's planner is not thread-safe (only fftw_execute is), and runs
     * end their spectra on several threads at once (sim_run_all) */
    pthread_mutex_lock(&result_fftw_planner);
    fftw_plan plan = fftw_plan_dft_r2c_1d(n, in, outc, FFTW_ESTIMATE);
    pthread_mutex_unlock(&result_fftw_planner);
    if (!plan) {
        fftw_free(in);
        fftw_free(outc);
        return ives_err_set(err, "spectrum: FFTW could not plan a transform of %d samples", n);
    }
    fftw_execute(plan);
    for (int k = 0; k <= n / 2; k++) {
        double mag = hypot(outc[k][0], outc[k][1]) / n;
        amp[k] = (k == 0 || (n % 2 == 0 && k == n / 2)) ? mag : 2.0 * mag;
    }
    pthread_mutex_lock(&result_fftw_planner);
    fftw_destroy_plan(plan);
    pthread_mutex_unlock(&result_fftw_planner);
    fftw_free(in);
    fftw_free(outc);
    return 0;
}

/* The window's spectrum: of all its records at once, or (a window longer
 * than IVES_SPECTRUM_SEGMENT) the RMS average of its whole segments' spectra;
 * a long window whose segments were all cut short by lost records falls
 * back to the records held. */
static int result_write_spectrum(struct ives_run_result *res, struct ives_err *err)
{
    bool averaged = res->n_segments > 0;
    int n = averaged ? (int)res->segment : (int)res->win_fill;
    if (n < 2)
        return ives_err_set(err, "spectrum: the RMS window holds fewer than 2 samples");
    char path[CFG_PATH_MAX + 160];
    if (result_path(res, "_spectrum.csv", path, sizeof path, err) < 0)
        return -1;
    int rc = -1;
    const size_t nf = (size_t)n / 2 + 1;
    double *amp = malloc(sizeof(double) * nf * 2);
    if (!amp)
        return ives_err_set(err, "spectrum: out of memory");
    double *amp_sma = amp, *amp_ecc = amp + nf;
    if (averaged) {
        for (size_t k = 0; k < nf; k++) {
            amp_sma[k] = sqrt(res->seg_power[k] / (double)res->n_segments);
            amp_ecc[k] = sqrt(res->seg_power[nf + k] / (double)res->n_segments);
        }
    } else if (result_amplitude_spectrum(res->win_ecc, n, amp_ecc, err) < 0 ||
               result_amplitude_spectrum(res->win_sma, n, amp_sma, err) < 0) {
        goto out_free_amp;
    }
    FILE *fp = fopen(path, "w");
    if (!fp) {
        ives_err_set(err, "%s: cannot write: %s", path, strerror(errno));
        goto out_free_amp;
    }
    fprintf(fp, "f_hz,sma_amp_mps2,ecc_amp_m\n");
    for (int k = 0; k <= n / 2; k++)
        fprintf(fp, "%.6f,%.9g,%.9g\n", k / (n * res->substep_s), amp_sma[k], amp_ecc[k]);
    if (ives_file_close_stream(fp, path, err) < 0)
        goto out_free_amp;
    rc = 0;

out_free_amp:
    free(amp);
    return rc;
}

/* What only the running needs: the open time series and the window. */
static void result_free_run(struct ives_run_result *res)
{
    if (res->csv)
        fclose(res->csv);
    res->csv = NULL;
    free(res->win_sma);
    free(res->win_ecc);
    free(res->seg_power);
    res->win_sma = res->win_ecc = res->seg_power = NULL;
    res->win_cap = res->win_fill = 0;
}

int ives_run_result_end(struct ives_run_result *res, struct ives_err *err)
{
    int rc = -1;
    if (res->n_window == 0) {
        ives_err_set(err, "no sample in the RMS window [%g, %g] s", res->window_lo_s + 0.5 * res->substep_s,
                     res->window_hi_s - 0.5 * res->substep_s);
        goto out_free;
    }
    double dn = (double)res->n_window;
    res->rms.sma = sqrt(res->sum_sq[0] / dn);
    res->rms.ecc = sqrt(res->sum_sq[1] / dn);
    res->rms.rs = sqrt(res->sum_sq[2] / dn);
    res->rms.td = sqrt(res->sum_sq[3] / dn);
    res->rms.sma_wk = sqrt(res->sum_sq[4] / dn);
    res->saturated = res->n_rec ? (double)res->n_saturated / (double)res->n_rec : 0.0;
    if (res->dir[0] && result_write_spectrum(res, err) < 0)
        goto out_free;
    if (res->csv) {
        FILE *fp = res->csv;
        res->csv = NULL;
        char path[CFG_PATH_MAX + 160];
        result_path(res, ".csv", path, sizeof path, NULL);
        if (ives_file_close_stream(fp, path, err) < 0)
            goto out_free;
    }
    rc = 0;

out_free:
    result_free_run(res);
    return rc;
}

int ives_run_result_rt(struct ives_run_result *res)
{
    if (!res->rt)
        res->rt = calloc(1, sizeof *res->rt);
    return res->rt ? 0 : -1;
}

int ives_rt_longest_outage(const struct ives_rt_result *rt)
{
    int k = -1;
    for (int i = 0; i < rt->n_uses; i++)
        if (rt->use[i].physics && rt->use[i].outages && (k < 0 || rt->use[i].outage_s > rt->use[k].outage_s))
            k = i;
    return k;
}

double ives_rt_miss_pct(const struct ives_rt_service *v)
{
    uint64_t periods = v->slots + v->skipped;
    /* a skipped period is one the service never ran: missed as well */
    return periods ? 100.0 * (double)(v->misses + v->skipped) / (double)periods : 0.0;
}

bool ives_rt_kept_time(const struct ives_scenario *s, const struct ives_rt_service *v)
{
    return ives_rt_miss_pct(v) <= s->realtime.max_miss_pct;
}

/* Appends one reason to why, "; " between. */
static void rt_why_add(char *why, size_t size, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void rt_why_add(char *why, size_t size, const char *fmt, ...)
{
    size_t n = strlen(why);
    if (n && n + 2 < size) {
        memcpy(why + n, "; ", 3);
        n += 2;
    }
    if (n + 1 >= size)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why + n, size - n, fmt, ap);
    va_end(ap);
}

void ives_rt_distrust(const struct ives_scenario *s, const struct ives_run_result *runs, int n_runs, char *why,
                      size_t size)
{
    /* the first of each kind: the tables show the rest */
    bool outage = false, slow = false;
    for (int i = 0; i < n_runs; i++) {
        const struct ives_rt_result *rt = runs[i].rt;
        if (!rt)
            continue;
        /* the longest names it: a stopped producer, not a loaded machine's hiccup */
        int k = outage ? -1 : ives_rt_longest_outage(rt);
        if (k >= 0) {
            const struct ives_rt_use *u = &rt->use[k];
            outage = true;
            rt_why_add(why, size, "a physics outage in run %d: %s (%s -> %s) was stale from t = %.3f s for %.3f s "
                       "(the longest of %u outage%s, %.3f s in all; realtime.max_stale_periods = %d)", i + 1, u->topic,
                       u->publisher, u->consumer, u->outage_start_s, u->outage_s, (unsigned)u->outages,
                       u->outages == 1 ? "" : "s", u->outage_total_s, s->realtime.max_stale_periods);
        }
        for (int k = 0; k < rt->n_services && !slow; k++) {
            const struct ives_rt_service *v = &rt->service[k];
            if (ives_rt_kept_time(s, v))
                continue;
            double pct = ives_rt_miss_pct(v);
            slow = true;
            rt_why_add(why, size, "the machine could not keep real time: the %s missed %.2f %% of its periods in "
                       "run %d (%llu of %llu; realtime.max_miss_pct = %g)", v->name, pct, i + 1,
                       (unsigned long long)(v->misses + v->skipped), (unsigned long long)(v->slots + v->skipped),
                       s->realtime.max_miss_pct);
        }
    }
}

void ives_run_result_free(struct ives_run_result *res)
{
    result_free_run(res);
    free(res->rt);
    res->rt = NULL;
}
