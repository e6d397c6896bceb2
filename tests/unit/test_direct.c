/*
 * test_direct: the direct design's linear model (services/synth/synth_direct.c)
 * and the shipped direct designs (deploy/gains/direct-*.json) on the paper's
 * scenario:
 *   - the RMS integrals scale as the road's PSD (class C has 4 times class
 *     B's G_d(n0): every RMS doubles), converge on a finer grid, and do not
 *     depend on the delay when there is no feedback;
 *   - the margin the design constrains is the exact delay margin of the
 *     loop that ives-synth --check analyses;
 *   - every gain the delay schedule can use (the designs for 0, 2, 5, 10,
 *     15, 30 and 40 ms and every interpolation between them, in 1 ms steps)
 *     keeps at least 5 ms of delay margin beyond its own delay (the designs
 *     themselves keep 10 ms), so that the scheduled loop is
 *     stable at each frozen delay (docs/controller.md, "Delay-scheduled
 *     control"). Units: ms, m/s^2.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "controller_model.h"
#include "ives_gains.h"
#include "ives_scenario.h"
#include "ives_test.h"
#include "loop_analysis.h"
#include "synth_direct.h"
#include "synth_model.h"

static int load_paper(struct ives_scenario *s, const char *const *sets, int n_sets)
{
    const char *src = getenv("IVES_SOURCE_DIR");
    char path[1024];
    snprintf(path, sizeof path, "%s/deploy/scenarios/paper.ini", src ? src : ".");
    struct ives_err err;
    int rc = ives_scenario_load(s, path, sets, n_sets, &err);
    CHECK(rc == 0, "loading %s: %s", path, rc == 0 ? "" : err.msg);
    return rc;
}

static void test_linear_model(void)
{
    struct ives_scenario s;
    if (load_paper(&s, NULL, 0) < 0)
        return;
    struct ives_err err;
    struct synth_design d;
    CHECK(synth_design_model(&s, &d, &err) == 0, "design model: %s", err.msg);
    struct synth_direct_params p;
    CHECK(synth_direct_params_init(&p, &d, &s, 0.015, SYNTH_OBJ_SMA, &err) == 0, "params: %s", err.msg);
    const double k[SYNTH_N] = {1783.99, 683.33, 34.43, -1136.6, -441.59, -30386.4, -2573.6, 1636.8, 125895.5};
    struct synth_direct_eval e, e_fine, e0, e0_late;
    CHECK(synth_direct_evaluate(&d, &p, k, &e, &err) == 0, "evaluate: %s", err.msg);

    /* a finer grid changes the RMS by less than 0.5 % */
    struct synth_direct_params pf = p;
    pf.n_freq = 4 * p.n_freq;
    CHECK(synth_direct_evaluate(&d, &pf, k, &e_fine, &err) == 0, "evaluate: %s", err.msg);
    CHECK(fabs(e_fine.sma / e.sma - 1.0) < 5e-3, "grid: SMA %g on %d points, %g on %d", e.sma, p.n_freq,
          e_fine.sma, pf.n_freq);

    /* the RMS values are linear in the road: class C has 4 times the PSD */
    struct ives_scenario sc;
    const char *set_c[] = {"road.iso_class=C"};
    if (load_paper(&sc, set_c, 1) == 0) {
        struct synth_direct_params pc;
        struct synth_direct_eval ec;
        CHECK(synth_direct_params_init(&pc, &d, &sc, 0.015, SYNTH_OBJ_SMA, &err) == 0, "params: %s", err.msg);
        CHECK(synth_direct_evaluate(&d, &pc, k, &ec, &err) == 0, "evaluate: %s", err.msg);
        CHECK(fabs(ec.sma / e.sma - 2.0) < 1e-9 && fabs(ec.td / e.td - 2.0) < 1e-9 && fabs(ec.u / e.u - 2.0) < 1e-9,
              "class C / class B: SMA %g, TD %g, u %g; expected 2", ec.sma / e.sma, ec.td / e.td, ec.u / e.u);
        ives_scenario_free(&sc);
    }

    /* without feedback the delay changes nothing; with it, it does */
    const double zero[SYNTH_N] = {0};
    struct synth_direct_params p40 = p;
    p40.tau_d_s = 0.040;
    CHECK(synth_direct_evaluate(&d, &p, zero, &e0, &err) == 0 && synth_direct_evaluate(&d, &p40, zero, &e0_late, &err) == 0,
          "evaluate: %s", err.msg);
    CHECK(e0.sma == e0_late.sma && e0.u == 0.0, "K = 0: SMA %g at 15 ms, %g at 40 ms, u %g", e0.sma, e0_late.sma, e0.u);
    CHECK(fabs(e0.td / p.td_passive_m - 1.0) < 1e-12, "K = 0 is the passive DVAS the TD bound refers to");
    struct synth_direct_eval e_late;
    CHECK(synth_direct_evaluate(&d, &p40, k, &e_late, &err) == 0, "evaluate: %s", err.msg);
    CHECK(e_late.sma != e.sma, "with feedback the delay matters: %g at 15 ms, %g at 40 ms", e.sma, e_late.sma);

    /* the margin is --check's: the exact delay margin of the plant loop */
    struct loop_system ls;
    struct loop_report r;
    synth_plant_loop(&d, k, &ls);
    CHECK(loop_analyse(&ls, 1e-3, 5e3, &r, &err) == 0, "loop_analyse: %s", err.msg);
    CHECK(r.delay_margin_s == e.margin_s, "margin: design %g ms, --check %g ms", e.margin_s * 1e3,
          r.delay_margin_s * 1e3);
    ives_scenario_free(&s);
}

static void test_schedule_margins(void)
{
    struct ives_scenario s;
    if (load_paper(&s, NULL, 0) < 0)
        return;
    const char *src = getenv("IVES_SOURCE_DIR");
    struct ives_err err;
    struct synth_design d;
    CHECK(synth_design_model(&s, &d, &err) == 0, "design model: %s", err.msg);
    struct controller_gains g;
    memset(&g, 0, sizeof g);
    const int taus[] = {0, 2, 5, 10, 15, 30, 40};
    g.n_schedule = 7;
    for (int j = 0; j < 7; j++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/deploy/gains/direct-tau%d.json", src ? src : ".", taus[j]);
        struct controller_gains one;
        int rc = ives_gains_load(path, &one, &err);
        CHECK(rc == 0, "%s: %s", path, rc == 0 ? "" : err.msg);
        if (rc < 0)
            goto out;
        g.schedule_tau_ms[j] = taus[j];
        memcpy(g.schedule_k[j], one.k, sizeof one.k);
    }
    /* the loop's own delay: one controller period and half of the hold */
    const double own_ms = 1.5 * s.controller.period_steps * s.run.exchange_us * 1e-3;
    double worst = INFINITY, worst_at = 0.0;
    for (int tau = 0; tau <= 40; tau++) {
        double k[IVES_NSTATE22];
        controller_schedule_gain(&g, tau, k);
        struct loop_system ls;
        struct loop_report r;
        synth_plant_loop(&d, k, &ls);
        if (loop_analyse_margin(&ls, 1e-3, 5e3, &r, &err) < 0) {
            CHECK(0, "loop_analyse_margin: %s", err.msg);
            goto out;
        }
        CHECK(r.closed_loop_stable, "the gain for %d ms is stable at no delay", tau);
        double left = r.delay_margin_s * 1e3 - own_ms - tau;
        if (getenv("IVES_TEST_VERBOSE"))
            printf("  %2d ms: margin %.2f ms, beyond %.2f\n", tau, r.delay_margin_s * 1e3, left);
        if (left < worst) {
            worst = left;
            worst_at = tau;
        }
    }
    /* each design keeps 10 ms beyond its delay; a gain between two of them
     * keeps less, since margins are not linear in the gain, and must keep
     * at least half of it (hence the designs at 2, 5 and 10 ms, where the
     * margin changes fastest; docs/controller.md) */
    CHECK(worst >= 5.0, "a scheduled gain with %.2f ms of margin beyond its own delay (at %g ms)", worst, worst_at);
    printf("schedule: least margin beyond the scheduled delay and the loop's own %.1f ms: %.2f ms, at %g ms\n",
           own_ms, worst, worst_at);
out:
    ives_scenario_free(&s);
}

int main(void)
{
    test_linear_model();
    test_schedule_margins();
    return ives_test_finish("direct");
}
