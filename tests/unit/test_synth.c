/*
 * test_synth: the H-infinity synthesis (eqs. 31-34) on the scenario defaults:
 * the returned gains satisfy their LMIs (re-assembled and checked with
 * LAPACKE eigenvalues), the delay-free gamma bounds the closed loop's swept
 * H-infinity norm, the delay-dependent design keeps the loop stable for every
 * delay up to its tau_max (exact delay margin), the minimal form of eq. 23 is
 * exact, and the plant hash follows the design parameters.
 */
#include <math.h>
#include <string.h>

#include "ives_scenario.h"
#include "ives_test.h"
#include "loop_analysis.h"
#include "synth_model.h"

static void test_minimal_form(const struct synth_design *d)
{
    /* S A = A_r S and C1 = C1_r S on the eq. 22 state */
    double worst = 0.0, scale = 0.0;
    for (int i = 0; i < SYNTH_NR; i++)
        for (int j = 0; j < SYNTH_N; j++) {
            double sa = 0.0, as = 0.0;
            for (int k = 0; k < SYNTH_N; k++)
                sa += d->s[i * SYNTH_N + k] * d->a[k * SYNTH_N + j];
            for (int k = 0; k < SYNTH_NR; k++)
                as += d->ar[i * SYNTH_NR + k] * d->s[k * SYNTH_N + j];
            worst = fmax(worst, fabs(sa - as));
            scale = fmax(scale, fabs(sa));
        }
    CHECK(worst <= 1e-12 * scale, "S A = A_r S: residual %g of %g", worst, scale);
    /* the rigid mode (all velocities equal) is in the null space of A's rows */
    double v0[SYNTH_N] = {1, 1, 1, 1, 1, 0, 0, 0, 0}, r = 0.0;
    for (int i = 0; i < SYNTH_N; i++) {
        double av = 0.0;
        for (int k = 0; k < SYNTH_N; k++)
            av += d->a[i * SYNTH_N + k] * v0[k];
        r = fmax(r, fabs(av));
    }
    CHECK(r <= 1e-9, "A has the rigid-body eigenvector with eigenvalue 0 (|A v0| = %g)", r);
}

/* The gain on the synthesis model (the linearised plant): stability, margin, H-inf. */
static int analyse_plant(const struct synth_design *d, const double k[SYNTH_N], struct loop_report *r)
{
    struct ives_err err;
    struct loop_system ls;
    synth_plant_loop(d, k, &ls);
    CHECK(ls.k[SYNTH_NP - 1] == 0.0, "no gain on the contact deflection");
    int rc = loop_analyse(&ls, 1e-3, 5e3, r, &err);
    CHECK(rc == 0, "loop_analyse: %s", err.msg);
    return rc;
}

static void test_delay_free(const struct ives_scenario *s, const struct synth_design *d, double *gamma_c)
{
    struct ives_err err;
    struct synth_gains g;
    int found = synth_search_delay_free(d, &s->synth, &g, NULL, NULL, &err);
    CHECK(found == 1, "delay-free design feasible (%s)", found < 0 ? err.msg : "none feasible");
    if (found != 1)
        return;
    *gamma_c = g.gamma;
    /* the LMIs ask F <= -1e-7 I; at least a tenth of that margin must survive
     * the independent re-assembly (CSDP's reduced-accuracy answers keep
     * about half of it) */
    CHECK(g.lmi_max_eig <= -1e-8, "eqs. 33-34 hold at the solution: largest eigenvalue %g", g.lmi_max_eig);
    struct loop_report r;
    if (analyse_plant(d, g.k, &r) < 0)
        return;
    printf("  K_c: gamma %.6g, swept H-inf %.6g, delay margin %g ms\n", g.gamma, r.hinf_norm,
           r.delay_margin_s * 1e3);
    CHECK(r.closed_loop_stable, "K_c stabilises the synthesis model");
    CHECK(r.hinf_norm <= g.gamma * (1.0 + 1e-3), "gamma_c %g bounds the swept H-inf norm %g", g.gamma,
          r.hinf_norm);
    /* and nearly attains it: the LMI optimum is a real H-inf design, not a loose bound */
    CHECK(r.hinf_norm >= 0.9 * g.gamma, "the swept H-inf norm %g is within 10 %% of gamma_c %g", r.hinf_norm,
          g.gamma);
}

static void test_delay_dependent(const struct ives_scenario *s, const struct synth_design *d, double gamma_c)
{
    struct ives_err err;
    struct synth_gains g;
    const double tau = 1e-3;
    int found = synth_search_delay_dependent(d, &s->synth, tau, &g, NULL, NULL, &err);
    CHECK(found == 1, "delay-dependent design feasible at tau_max = 1 ms (%s)",
          found < 0 ? err.msg : "none feasible");
    if (found != 1)
        return;
    CHECK(g.lmi_max_eig <= -1e-8, "eqs. 31-32 hold at the solution: largest eigenvalue %g", g.lmi_max_eig);
    struct loop_report r;
    if (analyse_plant(d, g.k, &r) < 0)
        return;
    printf("  K_t(1 ms): gamma %.6g (gamma_c %.6g), delay margin %g ms\n", g.gamma, gamma_c,
           r.delay_margin_s * 1e3);
    CHECK(r.closed_loop_stable, "K_t stabilises the synthesis model at tau = 0");
    CHECK(r.delay_margin_s >= tau, "the certified delay is inside the exact margin: %g s >= %g s",
          r.delay_margin_s, tau);
    CHECK(r.hinf_norm <= g.gamma * (1.0 + 1e-3), "gamma_t %g bounds the swept H-inf norm %g at tau = 0",
          g.gamma, r.hinf_norm);
}

static void test_hash(const struct ives_scenario *s)
{
    char a[IVES_PLANT_HASH_LEN], b[IVES_PLANT_HASH_LEN], c[IVES_PLANT_HASH_LEN];
    struct ives_scenario t = *s;
    ives_plant_hash(s, a);
    ives_plant_hash(&t, b);
    t.plant.k_s *= 1.0 + 1e-12;
    ives_plant_hash(&t, c);
    CHECK(strcmp(a, b) == 0, "the hash is a function of the parameters");
    CHECK(strcmp(a, c) != 0, "the hash changes with plant.k_s");
    t = *s;
    t.road.seed = 99;
    ives_plant_hash(&t, c);
    CHECK(strcmp(a, c) == 0, "the hash ignores what the design model does not use (road.seed)");
}

int main(void)
{
    const struct ives_scenario *s = ives_test_defaults();
    struct synth_design d;
    struct ives_err err;
    CHECK(synth_design_model(s, &d, &err) == 0, "design model: %s", err.msg);
    test_minimal_form(&d);
    double gamma_c = NAN;
    test_delay_free(s, &d, &gamma_c);
    test_delay_dependent(s, &d, gamma_c);
    test_hash(s);
    return ives_test_finish("synth");
}
