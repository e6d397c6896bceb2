/*
 * test_rt: the pieces of the real-time mode that can be wrong without DDS:
 * the latency histogram (bins, quantiles to half a bin, merging), the
 * generator (reproducible from its seed, uniform and normal moments), the
 * injected latency (the jitter forms and their bounds, the loss share, the
 * parsing of the keys), and the pacing (deadline misses, skipped periods
 * rather than catching up, absolute deadlines). Units: ns, ms.
 */
#include <math.h>
#include <string.h>

#include "ives_clock.h"
#include "ives_hist.h"
#include "ives_latency.h"
#include "ives_pace.h"
#include "ives_rng.h"
#include "ives_test.h"

static struct ives_hist hist_a, hist_b;

static void test_hist(void)
{
    struct ives_hist *h = &hist_a;
    ives_hist_reset(h);
    CHECK(ives_hist_quantile(h, 0.5) == 0, "empty: 0");
    /* 1000 values of 1..1000 us: the p50 is 500 us, read within half a 1 us bin */
    for (int i = 1; i <= 1000; i++)
        ives_hist_add(h, i * 1000);
    CHECK(h->count == 1000 && h->min_ns == 1000 && h->max_ns == 1000000, "count and extremes");
    CHECK_NEAR((double)ives_hist_quantile(h, 0.5), 500000.0, 500.0, "p50 in the 1 us bins");
    CHECK_NEAR((double)ives_hist_quantile(h, 0.99), 990000.0, 500.0, "p99");
    CHECK_NEAR(ives_hist_mean(h), 500500.0, 1e-6, "mean");
    CHECK(ives_hist_quantile(h, 1.0) == 1000000 && ives_hist_quantile(h, 0.0) == 1000, "quantiles 0 and 1");
    /* 15 ms sits in a 100 us bin: read within 50 us */
    ives_hist_reset(h);
    for (int i = 0; i < 100; i++)
        ives_hist_add(h, 15000000 + i * 100);
    CHECK_NEAR((double)ives_hist_quantile(h, 0.5), 15005000.0, 50000.0, "15 ms within half a bin");
    /* bins: each value's bin holds it, and the layout is contiguous */
    const int64_t probes[] = {0, 999, 1000, 999999, 1000000, 1000001, 9999999, 10000000, 123456789,
                              999999999, 1000000000, 9999999999LL};
    for (size_t i = 0; i < sizeof probes / sizeof probes[0]; i++) {
        int64_t lo, hi;
        int b = ives_hist_bin_of(probes[i]);
        ives_hist_bin_bounds(b, &lo, &hi);
        CHECK(probes[i] >= lo && probes[i] < hi, "%lld in its bin [%lld, %lld)", (long long)probes[i],
              (long long)lo, (long long)hi);
    }
    for (int b = 0; b + 1 < IVES_HIST_BINS - 1; b++) {
        int64_t lo, hi, lo2, hi2;
        ives_hist_bin_bounds(b, &lo, &hi);
        ives_hist_bin_bounds(b + 1, &lo2, &hi2);
        if (hi != lo2) {
            CHECK(hi == lo2, "bins %d and %d touch", b, b + 1);
            break;
        }
    }
    CHECK(ives_hist_bin_of(-5) == 0 && ives_hist_bin_of(INT64_C(100000000000)) == IVES_HIST_BINS - 1,
          "below and beyond the layout");
    /* merging is adding */
    ives_hist_reset(&hist_a);
    ives_hist_reset(&hist_b);
    for (int i = 0; i < 50; i++) {
        ives_hist_add(&hist_a, 2000 + i);
        ives_hist_add(&hist_b, 5000000 + i);
    }
    ives_hist_merge(&hist_a, &hist_b);
    CHECK(hist_a.count == 100 && hist_a.min_ns == 2000 && hist_a.max_ns == 5000049, "merged extremes");
    CHECK(ives_hist_quantile(&hist_a, 0.25) < 3000 && ives_hist_quantile(&hist_a, 0.75) > 4990000, "merged halves");
}

static void test_rng(void)
{
    struct ives_rng a, b;
    ives_rng_seed(&a, 42);
    ives_rng_seed(&b, 42);
    int same = 1;
    for (int i = 0; i < 1000; i++)
        same &= ives_rng_next(&a) == ives_rng_next(&b);
    CHECK(same, "the same seed gives the same stream");
    ives_rng_seed(&b, 43);
    CHECK(ives_rng_next(&a) != ives_rng_next(&b), "another seed gives another stream");
    double s = 0, s2 = 0, n1 = 0, n2 = 0, umin = 1.0, umax = 0.0;
    const int n = 200000;
    for (int i = 0; i < n; i++) {
        double u = ives_rng_uniform(&a);
        umin = fmin(umin, u);
        umax = fmax(umax, u);
        s += u;
        s2 += u * u;
        double z = ives_rng_normal(&a);
        n1 += z;
        n2 += z * z;
    }
    CHECK(umin >= 0.0 && umax < 1.0, "uniform in [0, 1)");
    /* 5 standard errors: a failure is not luck */
    CHECK_NEAR(s / n, 0.5, 5 * sqrt(1.0 / 12 / n), "uniform mean");
    CHECK_NEAR(s2 / n - (s / n) * (s / n), 1.0 / 12, 0.002, "uniform variance");
    CHECK_NEAR(n1 / n, 0.0, 5 / sqrt((double)n), "normal mean");
    CHECK_NEAR(n2 / n, 1.0, 5 * sqrt(2.0 / n), "normal variance");
}

static void test_latency(void)
{
    int kind;
    double ms;
    struct ives_err err;
    CHECK(ives_latency_parse_jitter("none", &kind, &ms, &err) == 0 && kind == IVES_JITTER_NONE, "none");
    CHECK(ives_latency_parse_jitter("uniform:2.5", &kind, &ms, &err) == 0 && kind == IVES_JITTER_UNIFORM && ms == 2.5,
          "uniform:2.5");
    CHECK(ives_latency_parse_jitter("exp:3", &kind, &ms, &err) == 0 && kind == IVES_JITTER_EXP, "exp:3");
    const char *bad[] = {"normal", "normal:", "normal:-1", "normal:0", "normal:nan", "normal:1x", "gauss:1",
                         "uniform:2000", "exp:inf", ""};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        CHECK(ives_latency_parse_jitter(bad[i], &kind, &ms, &err) < 0, "'%s' refused", bad[i]);

    struct ives_rng r;
    ives_rng_seed(&r, 7);
    struct ives_link_latency fixed = {.delay_ms = 15.0, .jitter = IVES_JITTER_NONE};
    CHECK(ives_latency_draw(&fixed, 0.0, 1, &r) == 15000000, "a fixed 15 ms is 15 000 000 ns");
    CHECK(ives_latency_draw(&fixed, 5.0, 1, &r) == 20000000, "plus the run's extra delay");
    struct ives_link_latency step = {.delay_ms = 1.0, .step_ms = 30.0, .step_at_ns = 1500000000};
    CHECK(ives_latency_draw(&step, 0.0, 1499999999, &r) == 1000000, "before the step: 1 ms");
    CHECK(ives_latency_draw(&step, 0.0, 1500000000, &r) == 31000000, "from the step on: 31 ms");
    CHECK(ives_latency_active(&(struct ives_link_latency){.step_ms = 30.0}, 0.0), "a step alone injects");
    struct ives_link_latency uni = {.delay_ms = 2.0, .jitter = IVES_JITTER_UNIFORM, .jitter_ms = 1.0};
    double lo = 1e30, hi = 0, sum = 0;
    const int n = 20000;
    for (int i = 0; i < n; i++) {
        double d = ives_latency_draw(&uni, 0.0, 1, &r) * 1e-6;
        lo = fmin(lo, d);
        hi = fmax(hi, d);
        sum += d;
    }
    CHECK(lo >= 2.0 && hi <= 3.0, "uniform:1 on 2 ms stays in [2, 3] ms (%g, %g)", lo, hi);
    CHECK_NEAR(sum / n, 2.5, 0.02, "its mean is 2.5 ms");
    struct ives_link_latency ex = {.jitter = IVES_JITTER_EXP, .jitter_ms = 4.0};
    sum = 0;
    for (int i = 0; i < n; i++)
        sum += ives_latency_draw(&ex, 0.0, 1, &r) * 1e-6;
    CHECK_NEAR(sum / n, 4.0, 5 * 4.0 / sqrt((double)n), "exp:4 has a mean of 4 ms");
    struct ives_link_latency nrm = {.delay_ms = 0.5, .jitter = IVES_JITTER_NORMAL, .jitter_ms = 2.0};
    int neg = 0;
    for (int i = 0; i < n; i++)
        neg += ives_latency_draw(&nrm, 0.0, 1, &r) < 0;
    CHECK(neg == 0, "a normal jitter never gives a negative delay (clipped at 0)");
    struct ives_link_latency loss = {.loss_pct = 25.0};
    int dropped = 0;
    for (int i = 0; i < n; i++)
        dropped += ives_latency_draw(&loss, 0.0, 1, &r) < 0;
    CHECK_NEAR(dropped / (double)n, 0.25, 5 * sqrt(0.25 * 0.75 / n), "25 %% loss drops a quarter");
    CHECK(!ives_latency_active(&(struct ives_link_latency){0}, 0.0) && ives_latency_active(&fixed, 0.0) &&
              ives_latency_active(&(struct ives_link_latency){0}, 1.0), "what injects");
    /* the same scenario seed and link draw the same delays */
    struct ives_rng r1, r2;
    const struct ives_scenario *s = ives_test_defaults();
    ives_rng_seed(&r1, ives_latency_seed(s, 4, 4, 0));
    ives_rng_seed(&r2, ives_latency_seed(s, 4, 4, 0));
    int same = 1;
    for (int i = 0; i < 100; i++)
        same &= ives_latency_draw(&uni, 0.0, 1, &r1) == ives_latency_draw(&uni, 0.0, 1, &r2);
    CHECK(same, "reproducible from the scenario's seed");
    CHECK(ives_latency_seed(s, 4, 4, 0) != ives_latency_seed(s, 4, 4, 1) &&
              ives_latency_seed(s, 4, 4, 0) != ives_latency_seed(s, 0, 4, 0), "distinct streams per run and link");
}

static void test_pace(void)
{
    struct ives_pace p;
    const int64_t period = 1000000;
    /* misses without sleeping: done() at chosen instants */
    ives_pace_init(&p, 1000000000, period, 0, 100);
    p.k = 0;
    ives_pace_done(&p, 1000000000 + 900000);
    CHECK(p.misses == 0 && p.next == 1, "on time: the next slot");
    p.k = 1;
    ives_pace_done(&p, 1000000000 + 3500000); /* slot 1 ends 1.5 ms after slot 2 began */
    CHECK(p.misses == 1 && p.overrun_max_ns == 1500000, "a miss, with its overrun");
    CHECK(p.next == 4 && p.skipped == 2, "goes on at slot 4, skipping 2 and 3 (next %lld, skipped %llu)",
          (long long)p.next, (unsigned long long)p.skipped);
    /* an overrun of the run's last slots skips only the slots that exist */
    ives_pace_init(&p, 1000000000, period, 0, 10);
    p.k = 8;
    ives_pace_done(&p, 1000000000 + 14500000);
    CHECK(p.next == 10 && p.skipped == 1, "slot 8 overran to 14.5 ms: only slot 9 is skipped (next %lld, skipped %llu)",
          (long long)p.next, (unsigned long long)p.skipped);
    /* real sleeps: 20 slots of 2 ms, absolute deadlines */
    int64_t t0 = ives_mono_ns() + 5000000;
    ives_pace_init(&p, t0, 2000000, 500000, 20);
    int64_t k, last = -1;
    while ((k = ives_pace_next(&p)) >= 0) {
        CHECK(ives_mono_ns() >= ives_pace_slot_start(&p, k), "never wakes before the slot");
        last = k;
        ives_pace_done(&p, ives_mono_ns());
    }
    /* a loaded machine may skip slots, even the last one; none may be lost or counted twice */
    CHECK(p.slots + p.skipped == 20, "every slot run or skipped (%llu run, %llu skipped)",
          (unsigned long long)p.slots, (unsigned long long)p.skipped);
    CHECK(last >= 0 && last <= 19 && (p.misses > 0 || last == 19), "the last slot run is 19 unless slots were missed");
    CHECK(ives_mono_ns() >= t0 + 500000 + 19 * 2000000, "the last slot came at its time");
    CHECK(p.wake.count == p.slots, "a wake-up time per slot");
}

int main(void)
{
    test_hist();
    test_rng();
    test_latency();
    test_pace();
    return ives_test_finish("test_rt");
}
