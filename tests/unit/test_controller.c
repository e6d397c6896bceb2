/*
 * test_controller: the eq. 29 delayed state feedback u = sat(K x(t - tau)).
 * Checks that the delay line delays by exactly tau (in samples) and starts at
 * equilibrium, that saturation bounds u to +-u_max, that a controller step
 * combines delay, gain and saturation, that a tau which is not a whole number
 * of periods is refused, and that the gains loader returns the paper's
 * Section 4.1 K_t and K_c exactly and refuses malformed files by key.
 * Units: m/s and m (state), N (force), s (tau, period).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "controller_model.h"
#include "ives_gains.h"
#include "ives_test.h"

/* ------------------------------------------------------------ delay line */

static void test_delay_line_shift(void)
{
    const int delays[] = {0, 1, 2, 5, 40};
    for (size_t di = 0; di < sizeof delays / sizeof delays[0]; di++) {
        int d = delays[di];
        struct controller_delay *line = NULL;
        struct ives_err err = {{0}, 0};
        CHECK(controller_delay_create(&line, d, &err) == 0, "create d=%d: %s", d, err.msg);
        if (!line)
            continue;
        const int n_total = d + 30;
        const int impulse_at = 3;
        int impulse_seen_at = -1;
        int ramp_ok = 1, zeros_ok = 1;
        for (int n = 0; n < n_total; n++) {
            /* Component j carries ramp n*10 + j + 1 plus an impulse of 1000 at n = 3,
             * so a shift by the wrong amount or a swapped component shows. */
            double x[IVES_NSTATE22];
            for (int j = 0; j < IVES_NSTATE22; j++)
                x[j] = n * 10.0 + j + 1.0 + (n == impulse_at ? 1000.0 : 0.0);
            const double *y = controller_delay_push(line, x);
            int src = n - d;
            for (int j = 0; j < IVES_NSTATE22; j++) {
                double want = src < 0 ? 0.0
                    : src * 10.0 + j + 1.0 + (src == impulse_at ? 1000.0 : 0.0);
                if (y[j] != want)
                    ramp_ok = 0;
                if (src < 0 && y[j] != 0.0)
                    zeros_ok = 0;
            }
            /* The impulse shows as a jump of 1000 above the ramp. */
            if (src >= 0 && y[0] - (src * 10.0 + 1.0) == 1000.0)
                impulse_seen_at = n;
        }
        CHECK(ramp_ok, "d=%d: output is not the input shifted by exactly d samples", d);
        CHECK(zeros_ok, "d=%d: output before the start is not zero (equilibrium)", d);
        CHECK(impulse_seen_at == impulse_at + d, "d=%d: impulse pushed at %d came out at %d",
              d, impulse_at, impulse_seen_at);
        controller_delay_free(line);
    }
}

static void test_delay_line_zeros_before_start(void)
{
    struct controller_delay *line = NULL;
    struct ives_err err = {{0}, 0};
    CHECK(controller_delay_create(&line, 4, &err) == 0, "create: %s", err.msg);
    if (!line)
        return;
    double x[IVES_NSTATE22];
    for (int j = 0; j < IVES_NSTATE22; j++)
        x[j] = -7.5 + j;
    for (int n = 0; n < 4; n++) {
        const double *y = controller_delay_push(line, x);
        double sum_abs = 0.0;
        for (int j = 0; j < IVES_NSTATE22; j++)
            sum_abs += fabs(y[j]);
        CHECK(sum_abs == 0.0, "push %d of a delay of 4 returned a non-zero state", n);
    }
    const double *y = controller_delay_push(line, x);
    CHECK(y[0] == -7.5 && y[8] == 0.5, "5th push of a delay of 4 does not return the 1st sample");
    controller_delay_free(line);
}

static void test_delay_line_rejects_bad_length(void)
{
    struct controller_delay *line = (struct controller_delay *)&line; /* overwritten with NULL on error */
    struct ives_err err = {{0}, 0};
    CHECK(controller_delay_create(&line, -1, &err) != 0, "negative delay accepted");
    CHECK(line == NULL, "output not cleared on error");
    CHECK(strstr(err.msg, "delay_steps") != NULL, "message: %s", err.msg);
    CHECK(controller_delay_create(&line, CONTROLLER_DELAY_MAX_STEPS + 1, &err) != 0,
          "delay above the maximum accepted");
}

/* ------------------------------------------------------------ saturation */

static void test_saturation(void)
{
    CHECK(controller_saturate(3000.0, 2500.0) == 2500.0, "+ side not clipped");
    CHECK(controller_saturate(-3000.0, 2500.0) == -2500.0, "- side not clipped");
    CHECK(controller_saturate(1234.5, 2500.0) == 1234.5, "inside value changed");
    CHECK(controller_saturate(-1234.5, 2500.0) == -1234.5, "inside negative value changed");
    CHECK(controller_saturate(2500.0, 2500.0) == 2500.0, "boundary value changed");
    CHECK(controller_saturate(-2500.0, 2500.0) == -2500.0, "negative boundary changed");
    CHECK(controller_saturate(0.0, 2500.0) == 0.0, "zero changed");
}

/* ------------------------------------------------------------ controller */

static struct controller_gains simple_gains(void)
{
    struct controller_gains g;
    memset(&g, 0, sizeof g);
    snprintf(g.name, sizeof g.name, "test");
    /* Gains on a velocity and on a deflection, zero elsewhere, so a mix-up of
     * components changes u. */
    g.k[0] = -100.0;   /* N/(m/s) on zdot_s */
    g.k[5] = 1000.0;   /* N/m on z_ax - z_s */
    g.gamma = NAN;
    g.tau_max_ms = NAN;
    return g;
}

/* The test state at step n: zdot_s = 0.1 n, z_ax - z_s = 0.05 n sin(0.7 n)
 * (so u changes sign and grows past both clips); the components with zero
 * gain are large, so a gain applied to the wrong index shows. */
static void test_state(int n, struct ives_plant_state *s, int64_t period_ns)
{
    memset(s, 0, sizeof *s);
    s->t_ns = (int64_t)n * period_ns;
    for (int j = 0; j < IVES_NSTATE22; j++)
        s->x22[j] = 1e3 * (j + 1);
    s->x22[0] = 0.1 * n;
    s->x22[5] = 0.05 * n * sin(0.7 * n);
}

static double test_expected_u_raw(int src)
{
    if (src < 0)
        return 0.0;
    return -100.0 * 0.1 * src + 1000.0 * 0.05 * src * sin(0.7 * src);
}

static void test_controller_step_combines_delay_gain_saturation(void)
{
    struct controller_gains g = simple_gains();
    const double period_s = 1e-3, tau_s = 3e-3, u_max = 400.0;
    const int64_t period_ns = 1000000;
    struct controller_model *c = NULL;
    struct ives_err err = {{0}, 0};
    CHECK(controller_model_create(&c, &g, tau_s, period_s, u_max, &err) == 0, "create: %s", err.msg);
    if (!c)
        return;
    CHECK(controller_model_delay_steps(c) == 3, "delay steps %d, expected 3",
          controller_model_delay_steps(c));
    int saw_pos_clip = 0, saw_neg_clip = 0, saw_inside = 0;
    for (int n = 0; n < 60; n++) {
        struct ives_plant_state s;
        test_state(n, &s, period_ns);
        struct ives_control out;
        memset(&out, 0, sizeof out);
        int rc = controller_step(c, &s, s.t_ns + period_ns, &out, &err);
        CHECK(rc == 0, "step %d: %s", n, err.msg);
        double want_raw = test_expected_u_raw(n - 3);
        double want_u = want_raw > u_max ? u_max : (want_raw < -u_max ? -u_max : want_raw);
        CHECK_NEAR(out.u_raw_n, want_raw, 1e-9 * (1.0 + fabs(want_raw)), "u_raw = K x(t - tau)");
        if (fabs(want_raw) > u_max)
            CHECK(out.u_n == want_u, "step %d: u = %.9g, expected sat(%.9g) = %.9g",
                  n, out.u_n, want_raw, want_u);
        else
            CHECK_NEAR(out.u_n, want_raw, 1e-9 * (1.0 + fabs(want_raw)), "u inside the limits");
        CHECK(out.t_ns == s.t_ns + period_ns, "step %d: output stamp %lld", n, (long long)out.t_ns);
        if (want_raw > u_max) saw_pos_clip = 1;
        if (want_raw < -u_max) saw_neg_clip = 1;
        if (fabs(want_raw) < u_max && want_raw != 0.0) saw_inside = 1;
    }
    CHECK(saw_pos_clip && saw_neg_clip && saw_inside,
          "test inputs did not exercise both clips and the linear range");
    controller_model_free(c);
}

static void test_controller_step_rejects_bad_input(void)
{
    struct controller_gains g = simple_gains();
    const int64_t period_ns = 1000000;
    struct controller_model *c = NULL;
    struct ives_err err = {{0}, 0};
    CHECK(controller_model_create(&c, &g, 2e-3, 1e-3, 1e6, &err) == 0, "create: %s", err.msg);
    if (!c)
        return;
    struct ives_plant_state s;
    struct ives_control out;
    memset(&out, 0, sizeof out);
    test_state(0, &s, period_ns);
    CHECK(controller_step(c, &s, period_ns, &out, &err) == 0, "step 0: %s", err.msg);
    test_state(1, &s, period_ns);
    CHECK(controller_step(c, &s, 2 * period_ns, &out, &err) == 0, "step 1: %s", err.msg);

    /* A NaN at step 2 is refused and not pushed: the retried step 2 still gives x_0. */
    test_state(2, &s, period_ns);
    s.x22[3] = NAN;
    out.u_n = 12345.0;
    CHECK(controller_step(c, &s, 3 * period_ns, &out, &err) != 0, "NaN state accepted");
    CHECK(strstr(err.msg, "x22[3]") && strstr(err.msg, "zdot_ax"), "message: %s", err.msg);
    CHECK(out.u_n == 12345.0, "output written on error");
    s.x22[3] = INFINITY;
    CHECK(controller_step(c, &s, 3 * period_ns, &out, &err) != 0, "Inf state accepted");
    CHECK(strstr(err.msg, "not finite") != NULL, "message: %s", err.msg);

    /* Exchange rule: output stamped no later than the input is refused. */
    test_state(2, &s, period_ns);
    CHECK(controller_step(c, &s, s.t_ns, &out, &err) != 0, "output stamp == input stamp accepted");
    /* Skipping a period would silently change the delay. */
    test_state(3, &s, period_ns);
    CHECK(controller_step(c, &s, 4 * period_ns, &out, &err) != 0, "skipped period accepted");
    CHECK(strstr(err.msg, "one controller period") != NULL, "message: %s", err.msg);

    test_state(2, &s, period_ns);
    CHECK(controller_step(c, &s, 3 * period_ns, &out, &err) == 0, "retry step 2: %s", err.msg);
    CHECK_NEAR(out.u_raw_n, test_expected_u_raw(0), 1e-12, "after refused steps, u from x_0");
    test_state(3, &s, period_ns);
    CHECK(controller_step(c, &s, 4 * period_ns, &out, &err) == 0, "step 3: %s", err.msg);
    CHECK_NEAR(out.u_raw_n, test_expected_u_raw(1), 1e-12, "step 3 gives x_1");
    controller_model_free(c);
}

static void test_controller_create_checks(void)
{
    struct controller_gains g = simple_gains();
    struct controller_model *c = NULL;
    struct ives_err err = {{0}, 0};

    CHECK(controller_model_create(&c, &g, 15.5e-3, 1e-3, 2500.0, &err) != 0,
          "tau = 15.5 ms with a 1 ms period accepted");
    CHECK(strstr(err.msg, "controller.tau_ms = 15.5 is not a whole multiple of the "
                          "controller period 1 ms") != NULL, "message: %s", err.msg);
    CHECK(c == NULL, "output set on error");

    struct { double tau_s, period_s; int steps; } ok[] = {
        {0.0, 1e-3, 0}, {15e-3, 1e-3, 15}, {40e-3, 1e-3, 40},
        {40e-3, 1e-4, 400}, {0.3e-3, 0.1e-3, 3}, {0.07, 0.01, 7},
    };
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
        c = NULL;
        int rc = controller_model_create(&c, &g, ok[i].tau_s, ok[i].period_s, 2500.0, &err);
        CHECK(rc == 0, "tau %g s period %g s refused: %s", ok[i].tau_s, ok[i].period_s, err.msg);
        if (c) {
            CHECK(controller_model_delay_steps(c) == ok[i].steps, "tau %g / period %g: %d steps",
                  ok[i].tau_s, ok[i].period_s, controller_model_delay_steps(c));
            controller_model_free(c);
        }
    }
    c = NULL;
    CHECK(controller_model_create(&c, &g, 1e-3 * (1.0 + 1e-6), 1e-3, 2500.0, &err) != 0,
          "tau 1e-6 relative off a multiple accepted");
    CHECK(controller_model_create(&c, &g, -1e-3, 1e-3, 2500.0, &err) != 0, "negative tau accepted");
    CHECK(controller_model_create(&c, &g, NAN, 1e-3, 2500.0, &err) != 0, "NaN tau accepted");
    CHECK(controller_model_create(&c, &g, 0.0, 0.0, 2500.0, &err) != 0, "zero period accepted");
    CHECK(controller_model_create(&c, &g, 0.0, INFINITY, 2500.0, &err) != 0, "Inf period accepted");
    CHECK(controller_model_create(&c, &g, 0.0, 1e-3, 0.0, &err) != 0, "u_max = 0 accepted");
    CHECK(controller_model_create(&c, &g, 0.0, 1e-3, NAN, &err) != 0, "NaN u_max accepted");
    g.k[2] = INFINITY;
    CHECK(controller_model_create(&c, &g, 0.0, 1e-3, 2500.0, &err) != 0, "Inf gain accepted");
    CHECK(strstr(err.msg, "K[2]") != NULL, "message: %s", err.msg);
}

/* ------------------------------------------------------------ gains files */

static char tmp_dir[200];

static void preset_path(char *buf, size_t n, const char *file)
{
    const char *src = getenv("IVES_SOURCE_DIR");
    if (src && *src)
        snprintf(buf, n, "%s/deploy/gains/%s", src, file);
    else
        snprintf(buf, n, "../../deploy/gains/%s", file);
}

static void test_presets_are_the_paper_numbers(void)
{
    /* Section 4.1 of the paper, copied digit for digit. */
    static const double kt[IVES_NSTATE22] = {-18480.29, -1392.86, -587.89, -1687.74, -261.17,
                                              39039.25, 12710.53, 6087.22, -88442.36};
    static const double kc[IVES_NSTATE22] = {-19081.62, -1443.61, -609.36, -1746.70, -276.04,
                                              40139.99, 13055.35, 6380.52, -92866.90};
    struct { const char *file, *name; const double *k; double gamma, tau_max_ms; } presets[] = {
        {"paper-kt.json", "paper-kt", kt, 8.82, 40.0},
        {"paper-kc.json", "paper-kc", kc, 6.28, 0.0},
    };
    for (int p = 0; p < 2; p++) {
        char path[4096];
        preset_path(path, sizeof path, presets[p].file);
        struct controller_gains g;
        struct ives_err err = {{0}, 0};
        int rc = ives_gains_load(path, &g, &err);
        CHECK(rc == 0, "%s: %s", path, err.msg);
        if (rc != 0)
            continue;
        CHECK(strcmp(g.name, presets[p].name) == 0, "name '%s'", g.name);
        for (int i = 0; i < IVES_NSTATE22; i++)
            CHECK(g.k[i] == presets[p].k[i], "%s K[%d] = %.17g, paper %.17g",
                  presets[p].file, i, g.k[i], presets[p].k[i]);
        CHECK(g.gamma == presets[p].gamma, "%s gamma %.17g", presets[p].file, g.gamma);
        CHECK(g.tau_max_ms == presets[p].tau_max_ms, "%s tau_max_ms %.17g",
              presets[p].file, g.tau_max_ms);
        /* The sign argument of docs/model.md: an upward body
         * velocity alone must give a downward (negative) u, i.e. damping when
         * +u acts upward on m_s. */
        struct controller_model *c = NULL;
        CHECK(controller_model_create(&c, &g, 0.0, 1e-3, 1e9, &err) == 0, "create: %s", err.msg);
        if (c) {
            struct ives_plant_state s;
            memset(&s, 0, sizeof s);
            s.x22[0] = 0.1;
            struct ives_control out;
            CHECK(controller_step(c, &s, 1000000, &out, &err) == 0, "step: %s", err.msg);
            CHECK_NEAR(out.u_n, 0.1 * presets[p].k[0], 1e-9, "u for zdot_s = 0.1 m/s");
            CHECK(out.u_n < 0.0, "%s: body moving up gives u = %g >= 0", presets[p].file, out.u_n);
            controller_model_free(c);
        }
    }
}

/* Writes `text` to <tmp>/<file>, loads it, expects failure with every one of
 * the NULL-terminated `needles` in the message (and the path). */
static void expect_rejected(const char *file, const char *text, const char *const *needles)
{
    char path[256];
    snprintf(path, sizeof path, "%s/%s", tmp_dir, file);
    ives_test_write_file(path, text, strlen(text));
    struct controller_gains g;
    memset(&g, 0x5a, sizeof g);
    struct controller_gains before = g;
    struct ives_err err = {{0}, 0};
    int rc = ives_gains_load(path, &g, &err);
    CHECK(rc != 0, "%s accepted", file);
    CHECK(strstr(err.msg, path) != NULL, "%s: message does not name the file: %s", file, err.msg);
    for (int i = 0; needles[i]; i++)
        CHECK(strstr(err.msg, needles[i]) != NULL, "%s: message lacks \"%s\": %s",
              file, needles[i], err.msg);
    CHECK(memcmp(&g, &before, sizeof g) == 0, "%s: gains written on error", file);
    unlink(path);
}

#define K9 "[1, 2, 3, 4, 5, 6, 7, 8, 9]"

static void test_gains_rejected(void)
{
    expect_rejected("missing-k.json", "{\"name\": \"x\", \"gamma\": 1}",
                    (const char *const[]){"missing", "'K'", NULL});
    expect_rejected("missing-name.json", "{\"K\": " K9 "}",
                    (const char *const[]){"missing", "'name'", NULL});
    expect_rejected("k8.json", "{\"name\": \"x\", \"K\": [1, 2, 3, 4, 5, 6, 7, 8]}",
                    (const char *const[]){"'K'", "8 elements", NULL});
    expect_rejected("k10.json", "{\"name\": \"x\", \"K\": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]}",
                    (const char *const[]){"'K'", "10 elements", NULL});
    expect_rejected("k-string.json", "{\"name\": \"x\", \"K\": [1, 2, \"3\", 4, 5, 6, 7, 8, 9]}",
                    (const char *const[]){"'K'[2]", "zdot_ms", "string", NULL});
    expect_rejected("k-null.json", "{\"name\": \"x\", \"K\": [1, 2, 3, 4, 5, 6, 7, 8, null]}",
                    (const char *const[]){"'K'[8]", "null", NULL});
    expect_rejected("k-not-array.json", "{\"name\": \"x\", \"K\": 5}",
                    (const char *const[]){"'K'", "number", NULL});
    expect_rejected("unknown.json", "{\"name\": \"x\", \"K\": " K9 ", \"foo\": 1}",
                    (const char *const[]){"unknown key 'foo'", NULL});
    expect_rejected("duplicate.json", "{\"name\": \"x\", \"K\": " K9 ", \"K\": " K9 "}",
                    (const char *const[]){"'K'", "more than once", NULL});
    expect_rejected("inf.json", "{\"name\": \"x\", \"K\": [1, 2, 3, 4, 1e999, 6, 7, 8, 9]}",
                    (const char *const[]){"'K'[4]", "not finite", NULL});
    expect_rejected("gamma-inf.json", "{\"name\": \"x\", \"K\": " K9 ", \"gamma\": -1e999}",
                    (const char *const[]){"'gamma'", "not finite", NULL});
    expect_rejected("gamma-neg.json", "{\"name\": \"x\", \"K\": " K9 ", \"gamma\": -2}",
                    (const char *const[]){"'gamma'", "> 0", NULL});
    expect_rejected("gamma-str.json", "{\"name\": \"x\", \"K\": " K9 ", \"gamma\": \"8\"}",
                    (const char *const[]){"'gamma'", "string", NULL});
    expect_rejected("tau-neg.json", "{\"name\": \"x\", \"K\": " K9 ", \"tau_max_ms\": -1}",
                    (const char *const[]){"'tau_max_ms'", ">= 0", NULL});
    expect_rejected("source-num.json", "{\"name\": \"x\", \"K\": " K9 ", \"source\": 3}",
                    (const char *const[]){"'source'", "string", NULL});
    expect_rejected("name-num.json", "{\"name\": 3, \"K\": " K9 "}",
                    (const char *const[]){"'name'", "number", NULL});
    expect_rejected("name-empty.json", "{\"name\": \"\", \"K\": " K9 "}",
                    (const char *const[]){"'name'", "empty", NULL});
    char long_name[400];
    snprintf(long_name, sizeof long_name, "{\"name\": \"%0*d\", \"K\": " K9 "}", CONTROLLER_NAME_MAX, 0);
    expect_rejected("name-long.json", long_name, (const char *const[]){"'name'", "128", NULL});
    expect_rejected("array.json", K9, (const char *const[]){"top level", "array", NULL});
    /* The stray comma is on line 3, column 20: the message must say where. */
    expect_rejected("not-json.json", "{\n  \"name\": \"x\",\n  \"K\": [1, 2, 3,, 5, 6, 7, 8, 9]\n}\n",
                    (const char *const[]){"not JSON", "line 3", "byte offset", NULL});
    expect_rejected("empty.json", "  \n", (const char *const[]){"not JSON", "empty", NULL});
    expect_rejected("trailing.json", "{\"name\": \"x\", \"K\": " K9 "} x",
                    (const char *const[]){"not JSON", "after the top-level value", NULL});

    /* Just over 1 MiB of valid JSON whitespace: refused for its size alone. */
    size_t big_len = (size_t)IVES_GAINS_FILE_MAX + 1;
    char *big = malloc(big_len);
    CHECK(big != NULL, "malloc");
    if (big) {
        const char *body = "{\"name\": \"x\", \"K\": " K9 "}";
        memset(big, ' ', big_len);
        memcpy(big, body, strlen(body));
        char path[256];
        snprintf(path, sizeof path, "%s/big.json", tmp_dir);
        ives_test_write_file(path, big, big_len);
        struct controller_gains g;
        struct ives_err err = {{0}, 0};
        CHECK(ives_gains_load(path, &g, &err) != 0, "1 MiB + 1 byte file accepted");
        CHECK(strstr(err.msg, "1 MiB") != NULL, "message: %s", err.msg);
        /* Exactly 1 MiB is still accepted. */
        ives_test_write_file(path, big, big_len - 1);
        CHECK(ives_gains_load(path, &g, &err) == 0, "1 MiB file refused: %s", err.msg);
        unlink(path);
        free(big);
    }

    char missing[256];
    snprintf(missing, sizeof missing, "%s/does-not-exist.json", tmp_dir);
    struct controller_gains g;
    struct ives_err err = {{0}, 0};
    CHECK(ives_gains_load(missing, &g, &err) != 0, "missing file accepted");
    CHECK(strstr(err.msg, missing) && strstr(err.msg, "cannot open"), "message: %s", err.msg);
    CHECK(ives_gains_load(tmp_dir, &g, &err) != 0, "directory accepted");
}

static void test_gains_optional_keys(void)
{
    char path[256];
    snprintf(path, sizeof path, "%s/minimal.json", tmp_dir);
    const char *text = "{\"K\": [1e-3, -2, 3.5, 4, 5, 6, 7, 8, -9e4], \"name\": \"minimal\"}";
    ives_test_write_file(path, text, strlen(text));
    struct controller_gains g;
    struct ives_err err = {{0}, 0};
    CHECK(ives_gains_load(path, &g, &err) == 0, "minimal file refused: %s", err.msg);
    CHECK(strcmp(g.name, "minimal") == 0, "name");
    CHECK(g.k[0] == 1e-3 && g.k[2] == 3.5 && g.k[8] == -9e4, "K values");
    CHECK(isnan(g.gamma) && isnan(g.tau_max_ms), "absent optional values are not NaN");
    unlink(path);
}

/* A schedule of three designs, K_i = (i + 1) * [1 .. 9], at 0, 10 and 30 ms. */
static struct controller_gains schedule_gains(void)
{
    struct controller_gains g = simple_gains();
    g.n_schedule = 3;
    const double taus[3] = {0.0, 10.0, 30.0};
    for (int j = 0; j < 3; j++) {
        g.schedule_tau_ms[j] = taus[j];
        for (int i = 0; i < IVES_NSTATE22; i++)
            g.schedule_k[j][i] = (j + 1) * (i + 1);
    }
    return g;
}

static void test_schedule_interpolates(void)
{
    struct controller_gains g = schedule_gains();
    double k[IVES_NSTATE22];
    /* at a design point, exactly that design */
    controller_schedule_gain(&g, 10.0, k);
    CHECK(k[3] == 2.0 * 4.0, "at 10 ms: K[3] = %g, design 2 has 8", k[3]);
    /* halfway between two designs, the mean; a quarter of the way, a quarter */
    controller_schedule_gain(&g, 20.0, k);
    CHECK_NEAR(k[0], 2.5, 1e-12, "at 20 ms, K[0] between 2 and 3");
    controller_schedule_gain(&g, 2.5, k);
    CHECK_NEAR(k[8], 9.0 * 1.25, 1e-12, "at 2.5 ms, K[8] a quarter from 9 to 18");
    /* outside the designs, the end designs */
    controller_schedule_gain(&g, -5.0, k);
    CHECK(k[1] == 2.0, "below the first design: %g", k[1]);
    controller_schedule_gain(&g, 500.0, k);
    CHECK(k[1] == 6.0, "beyond the last design: %g", k[1]);
    /* continuity at the design points */
    double a[IVES_NSTATE22], b[IVES_NSTATE22];
    controller_schedule_gain(&g, 10.0 - 1e-9, a);
    controller_schedule_gain(&g, 10.0 + 1e-9, b);
    CHECK(fabs(a[8] - b[8]) < 1e-6, "continuous at 10 ms: %g vs %g", a[8], b[8]);

    /* a model built at tau = 20 ms uses the gain for 20 ms, and says so */
    struct controller_model *m = NULL;
    struct ives_err err;
    int rc = controller_model_create(&m, &g, 0.02, 0.001, 1e9, &err);
    CHECK(rc == 0, "a scheduled model: %s", rc == 0 ? "" : err.msg);
    if (rc == 0) {
        CHECK(controller_model_scheduled(m), "the model is scheduled");
        struct ives_plant_state st;
        memset(&st, 0, sizeof st);
        st.x22[0] = 1.0;
        struct ives_control out;
        rc = controller_feedback(m, &st, 1000000, &out, &err);
        CHECK(rc == 0 && fabs(out.u_raw_n - 2.5) < 1e-12, "u = K(20 ms) x: %g", out.u_raw_n);
        CHECK(out.tau_sched_ms == 20.0, "the output names the delay scheduled: %g", out.tau_sched_ms);
        controller_model_schedule(m, 30.0);
        rc = controller_feedback(m, &st, 1000000, &out, &err);
        CHECK(rc == 0 && out.u_raw_n == 3.0, "rescheduled to 30 ms: %g", out.u_raw_n);
        controller_model_free(m);
    }
    /* a fixed gain is not scheduled, and says -1 */
    struct controller_gains f = simple_gains();
    rc = controller_model_create(&m, &f, 0.0, 0.001, 1e9, &err);
    if (rc == 0) {
        struct ives_plant_state st;
        memset(&st, 0, sizeof st);
        struct ives_control out;
        controller_model_schedule(m, 30.0);
        CHECK(!controller_model_scheduled(m), "a fixed gain is not scheduled");
        CHECK(controller_feedback(m, &st, 1000000, &out, &err) == 0 && out.tau_sched_ms == -1.0,
              "a fixed gain's output: tau_sched %g", out.tau_sched_ms);
        controller_model_free(m);
    }
    /* a schedule that is not ascending is refused */
    g.schedule_tau_ms[2] = 5.0;
    rc = controller_model_create(&m, &g, 0.0, 0.001, 1e9, &err);
    CHECK(rc < 0 && strstr(err.msg, "ascending"), "a descending schedule is refused: %s", rc < 0 ? err.msg : "");
}

static void test_estimate_hysteresis(void)
{
    struct controller_delay_estimate e;
    const double dt = 0.001;
    controller_estimate_init(&e, dt, 40.0);
    /* before enough samples, the start value (the conservative design) */
    double tau = 0.0;
    for (int i = 0; i < CONTROLLER_ESTIMATE_MIN - 1; i++)
        tau = controller_estimate_push(&e, 1.2, dt);
    CHECK(tau == 40.0, "before %d samples it holds the start: %g", CONTROLLER_ESTIMATE_MIN, tau);
    /* then it locks on at once: 1.2 ms of loop delay is 0.2 ms beyond one period */
    tau = controller_estimate_push(&e, 1.2, dt);
    CHECK_NEAR(tau, 0.2, 1e-9, "locked on");
    /* it is the 95th percentile: 4 % of the samples at 20 ms do not move it */
    for (int i = 0; i < CONTROLLER_ESTIMATE_WINDOW; i++)
        tau = controller_estimate_push(&e, i % 25 == 0 ? 20.0 : 1.2, dt);
    CHECK_NEAR(tau, 0.2, 1e-9, "4 %% outliers leave the p95");
    /* a step to 31 ms: once 5 % of the window has it, it rises at once */
    int steps = 0;
    while (tau < 29.0 && steps < 1000) {
        tau = controller_estimate_push(&e, 31.0, dt);
        steps++;
    }
    CHECK(steps <= (int)(0.05 * CONTROLLER_ESTIMATE_WINDOW) + 2, "rose to 30 ms within %d periods", steps);
    CHECK_NEAR(tau, 30.0, 1e-9, "and to the new delay minus one period");
    /* an estimate 1.5 ms lower, within the hysteresis, does not move it */
    for (int i = 0; i < 3 * CONTROLLER_ESTIMATE_WINDOW; i++)
        tau = controller_estimate_push(&e, 29.5, dt);
    CHECK_NEAR(tau, 30.0, 1e-9, "within the hysteresis it stays");
    /* back to 1.2 ms: it falls no faster than its rate */
    double before = tau;
    int n = 2 * CONTROLLER_ESTIMATE_WINDOW;
    for (int i = 0; i < n; i++) {
        double prev = tau;
        tau = controller_estimate_push(&e, 1.2, dt);
        CHECK(prev - tau <= CONTROLLER_ESTIMATE_FALL_MS_PER_S * dt + 1e-12, "fell %g ms in one period", prev - tau);
    }
    CHECK(tau < before && tau >= before - CONTROLLER_ESTIMATE_FALL_MS_PER_S * n * dt - 1e-9,
          "falls slowly: %g ms after %d periods", tau, n);
    /* and settles within the hysteresis band above the estimate */
    for (int i = 0; i < 5000; i++)
        tau = controller_estimate_push(&e, 1.2, dt);
    CHECK(tau >= 0.2 - 1e-9 && tau <= 0.2 + CONTROLLER_ESTIMATE_HYST_MS + 1e-9, "settled at %g ms", tau);
    /* the percentile is the nearest-rank one, also for samples in any order */
    struct controller_delay_estimate r;
    controller_estimate_init(&r, dt, 0.0);
    double sorted[CONTROLLER_ESTIMATE_WINDOW];
    unsigned x = 12345u;
    for (int i = 0; i < CONTROLLER_ESTIMATE_WINDOW; i++) {
        x = x * 1103515245u + 12345u;
        sorted[i] = (double)(x >> 8 & 0xffff) * 1e-3;
        controller_estimate_push(&r, sorted[i], dt);
    }
    for (int i = 1; i < CONTROLLER_ESTIMATE_WINDOW; i++)
        for (int j = i; j > 0 && sorted[j - 1] > sorted[j]; j--) {
            double t = sorted[j];
            sorted[j] = sorted[j - 1];
            sorted[j - 1] = t;
        }
    int rank = (int)ceil(0.95 * CONTROLLER_ESTIMATE_WINDOW) - 1;
    CHECK(controller_estimate_p95(&r) == sorted[rank], "p95 %g, the %d-th of the sorted window %g",
          controller_estimate_p95(&r), rank + 1, sorted[rank]);
    /* a non-finite or negative sample is not taken */
    double p = controller_estimate_p95(&e);
    controller_estimate_push(&e, NAN, dt);
    controller_estimate_push(&e, -3.0, dt);
    CHECK(controller_estimate_p95(&e) == p, "bad samples are not taken");
}

int main(void)
{
    test_delay_line_shift();
    test_delay_line_zeros_before_start();
    test_delay_line_rejects_bad_length();
    test_saturation();
    test_controller_step_combines_delay_gain_saturation();
    test_controller_step_rejects_bad_input();
    test_controller_create_checks();
    test_presets_are_the_paper_numbers();
    test_schedule_interpolates();
    test_estimate_hysteresis();

    if (!ives_test_mkdtemp(tmp_dir, sizeof tmp_dir, "ives-test-controller")) {
        CHECK(0, "mkdtemp failed");
    } else {
        test_gains_rejected();
        test_gains_optional_keys();
        CHECK(rmdir(tmp_dir) == 0, "temp dir %s not empty at the end", tmp_dir);
    }
    return ives_test_finish("controller");
}
