/*
 * test_run_result: the run results of Tables 2 and 3 from known records
 * (common/scenario/ives_run_result.c): the ISO 2631-1 W_k RMS of a sine is
 * the weighting's gain times its RMS; the saturated share counts the records
 * at the actuator limit; the plant's account of the commands gives the
 * counts and a real-time run's outage windows; and runs that end their spectra on several threads
 * at once all succeed (FFTW's planner is not thread-safe).
 * Units: s, m/s^2, N.
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ives_run_result.h"
#include "ives_scenario.h"
#include "ives_test.h"
#include "ives_wk.h"

/* Case 1 over the defaults' 0-3 s, sampled every run.substep_us, with SMA a
 * sine of f_hz and u at the limit in the share `sat` of the records (the
 * first ones). */
static int feed_run(const struct ives_scenario *s, double f_hz, double sat, const char *dir,
                    struct ives_run_result *res, struct ives_err *err)
{
    struct ives_run_spec spec;
    memset(&spec, 0, sizeof spec);
    spec.case_no = 1;
    spec.structure = PLANT_PASSIVE;
    spec.uemf = true;
    if (ives_run_result_begin(res, s, &spec, NULL, dir, err) < 0)
        return -1;
    const double dt = s->run.substep_us * 1e-6;
    const long n = (long)floor(s->run.duration_s / dt + 0.5) + 1;
    for (long i = 0; i < n; i++) {
        struct ives_plant_record r;
        memset(&r, 0, sizeof r);
        r.t_s = (double)i * dt;
        r.sma = sin(2.0 * M_PI * f_hz * r.t_s);
        r.ecc = 1e-5 * cos(2.0 * M_PI * f_hz * r.t_s);
        r.u_n = (double)i < sat * (double)n ? s->controller.u_max_n : 0.5 * s->controller.u_max_n;
        if (ives_run_result_append(res, &r, 1, err) < 0) {
            ives_run_result_free(res);
            return -1;
        }
    }
    if (ives_run_result_end(res, err) < 0) {
        ives_run_result_free(res);
        return -1;
    }
    return 0;
}

struct spectra_job {
    const struct ives_scenario *s;
    char dir[320];
    int runs, failed;
    char msg[IVES_ERR_LEN];
};

static void *spectra_worker(void *arg)
{
    struct spectra_job *j = arg;
    for (int i = 0; i < j->runs; i++) {
        struct ives_run_result res;
        struct ives_err err;
        if (feed_run(j->s, 7.0, 0.0, j->dir, &res, &err) < 0) {
            j->failed++;
            snprintf(j->msg, sizeof j->msg, "%s", err.msg);
            continue;
        }
        ives_run_result_free(&res);
    }
    return NULL;
}

/* The plant's cumulative account, fed state by state as the recorder takes
 * it: the counts follow the newest, a late copy does not take them back;
 * the outage windows are rebuilt from the account's last outage, one that
 * came and went between two states the recorder lost is counted without a
 * window; and in lockstep (no real-time account) only the counts are kept. */
static void test_actuation_windows(void)
{
    struct ives_run_result res;
    memset(&res, 0, sizeof res);
    CHECK(ives_run_result_rt(&res) == 0, "out of memory");
    if (!res.rt)
        return;
    const int64_t ms = 1000000;
    const struct ives_actuation feed[] = {
        {.applied = 10, .outage_start_ns = -1, .outage_end_ns = -1},
        {.applied = 12, .clamped = 1, .outages = 1, .outage_start_ns = 12 * ms, .outage_end_ns = -1, .passive_ns = ms},
        {.applied = 12, .clamped = 1, .outages = 1, .outage_start_ns = 12 * ms, .outage_end_ns = -1,
         .passive_ns = 3 * ms},
        {.applied = 13, .clamped = 1, .outages = 1, .outage_start_ns = 12 * ms, .outage_end_ns = 15 * ms,
         .passive_ns = 3 * ms},
        {.applied = 11, .outage_start_ns = -1, .outage_end_ns = -1},  /* a late copy */
        /* outage 2 began and ended unseen; outage 3 lasts to the end */
        {.applied = 20, .clamped = 1, .outages = 3, .outage_start_ns = 30 * ms, .outage_end_ns = -1,
         .passive_ns = 6 * ms},
    };
    for (size_t i = 0; i < sizeof feed / sizeof feed[0]; i++)
        ives_run_result_actuation(&res, &feed[i]);
    const struct ives_rt_result *rt = res.rt;
    CHECK(res.commands_applied == 20 && res.commands_clamped == 1, "counts %llu applied, %llu clamped",
          (unsigned long long)res.commands_applied, (unsigned long long)res.commands_clamped);
    CHECK(rt->outages == 3 && rt->n_windows == 2, "%u outages, %d windows", (unsigned)rt->outages, rt->n_windows);
    if (rt->n_windows == 2) {
        CHECK_NEAR(rt->window[0].start_s, 0.012, 1e-12, "first outage's start");
        CHECK_NEAR(rt->window[0].end_s, 0.015, 1e-12, "first outage's end");
        CHECK_NEAR(rt->window[1].start_s, 0.030, 1e-12, "last outage's start");
        CHECK(rt->window[1].end_s < 0, "the last outage lasts to the end: %g", rt->window[1].end_s);
    }
    CHECK_NEAR(rt->passive_s, 0.006, 1e-12, "passive time");
    ives_run_result_free(&res);

    memset(&res, 0, sizeof res);
    ives_run_result_actuation(&res, &feed[5]);
    CHECK(res.commands_applied == 20 && !res.rt, "lockstep: the counts only");

    /* more outages than kept: the first ones, and the latest in the last slot */
    memset(&res, 0, sizeof res);
    CHECK(ives_run_result_rt(&res) == 0, "out of memory");
    if (!res.rt)
        return;
    const uint32_t n = IVES_RT_OUTAGES_MAX + 5;
    for (uint32_t k = 1; k <= n; k++) {
        struct ives_actuation a = {.outages = k, .outage_start_ns = (int64_t)k * 10 * ms,
                                   .outage_end_ns = k < n ? ((int64_t)k * 10 + 1) * ms : -1, .passive_ns = k * ms};
        ives_run_result_actuation(&res, &a);
    }
    rt = res.rt;
    CHECK(rt->outages == n && rt->n_windows == IVES_RT_OUTAGES_MAX, "%u outages, %d windows", (unsigned)rt->outages,
          rt->n_windows);
    CHECK_NEAR(rt->window[IVES_RT_OUTAGES_MAX - 2].start_s, (IVES_RT_OUTAGES_MAX - 1) * 0.010, 1e-12,
               "the last of the first outages kept");
    CHECK_NEAR(rt->window[IVES_RT_OUTAGES_MAX - 1].start_s, n * 0.010, 1e-12, "the latest outage is kept last");
    CHECK(rt->window[IVES_RT_OUTAGES_MAX - 1].end_s < 0, "the latest lasts to the end: %g",
          rt->window[IVES_RT_OUTAGES_MAX - 1].end_s);
    ives_run_result_free(&res);
}

int main(void)
{
    struct ives_scenario s = *ives_test_defaults();
    s.run.substep_us = 1000; /* 1 kHz: short runs, and W_k's warping still small at 4 Hz */
    struct ives_err err;
    struct ives_run_result res;
    test_actuation_windows();

    /* W_k: 4 Hz, where the standard's table gives 0.967 */
    int rc = feed_run(&s, 4.0, 0.0, NULL, &res, &err);
    CHECK(rc == 0, "a run of records: %s", rc == 0 ? "" : err.msg);
    if (rc == 0) {
        CHECK_NEAR(res.rms.sma, 1.0 / sqrt(2.0), 1e-3, "RMS of a unit sine");
        double ratio = res.rms.sma_wk / res.rms.sma;
        CHECK(fabs(ratio / ives_wk_gain(4.0) - 1.0) < 5e-3, "W_k RMS / RMS at 4 Hz: %.5f, weighting %.5f", ratio,
              ives_wk_gain(4.0));
        CHECK(res.saturated == 0.0, "no record at the limit: saturated %g", res.saturated);
        ives_run_result_free(&res);
    }
    /* at 16 Hz the weighting cuts the RMS to 0.768 */
    rc = feed_run(&s, 16.0, 0.25, NULL, &res, &err);
    CHECK(rc == 0, "a run of records: %s", rc == 0 ? "" : err.msg);
    if (rc == 0) {
        double ratio = res.rms.sma_wk / res.rms.sma;
        CHECK(fabs(ratio / ives_wk_gain(16.0) - 1.0) < 1e-2, "W_k RMS / RMS at 16 Hz: %.5f, weighting %.5f", ratio,
              ives_wk_gain(16.0));
        CHECK(fabs(res.saturated - 0.25) < 1e-3, "a quarter of the records at the limit: saturated %g", res.saturated);
        CHECK_NEAR(res.peak.u, s.controller.u_max_n, 1e-9, "peak |u|");
        ives_run_result_free(&res);
    }

    /* spectra ended on four threads at once, each run writing its files */
    char base[256];
    if (!ives_test_mkdtemp(base, sizeof base, "ives-run-result")) {
        CHECK(0, "cannot create a temporary folder");
        return ives_test_finish("run_result");
    }
    enum { NT = 4 };
    struct spectra_job jobs[NT];
    pthread_t th[NT];
    int started = 0;
    for (int i = 0; i < NT; i++) {
        memset(&jobs[i], 0, sizeof jobs[i]);
        jobs[i].s = &s;
        jobs[i].runs = 12;
        snprintf(jobs[i].dir, sizeof jobs[i].dir, "%s/t%d", base, i);
        if (mkdir(jobs[i].dir, 0700) != 0)
            continue;
        if (pthread_create(&th[i], NULL, spectra_worker, &jobs[i]) == 0)
            started++;
    }
    CHECK(started == NT, "started %d of %d threads", started, NT);
    for (int i = 0; i < started; i++) {
        pthread_join(th[i], NULL);
        CHECK(jobs[i].failed == 0, "thread %d: %d of %d runs failed: %s", i, jobs[i].failed, jobs[i].runs,
              jobs[i].msg);
    }
    for (int i = 0; i < NT; i++) {
        char path[512];
        snprintf(path, sizeof path, "%s/case1_tau0ms_uemfon_spectrum.csv", jobs[i].dir);
        CHECK(access(path, R_OK) == 0, "%s written", path);
        remove(path);
        snprintf(path, sizeof path, "%s/case1_tau0ms_uemfon.csv", jobs[i].dir);
        remove(path);
        rmdir(jobs[i].dir);
    }
    rmdir(base);
    return ives_test_finish("run_result");
}
