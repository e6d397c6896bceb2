/*
 * test_lmi: the LMI layer over CSDP (services/synth/lmi_sdp.c).
 * Every solution is checked independently: the eigenvalues of each F from
 * lmi_evaluate (LAPACKE dsyev) must be <= -margin/2, and the optimum is
 * compared with an analytic answer - the diagonal and the general Lyapunov
 * minimum trace (the latter from the Lyapunov equation solved by a Kronecker
 * system), the bounded-real-lemma gamma of 1/(s + a) (= 1/a) and of a
 * lightly damped second-order system (frequency sweep and closed form), and
 * a state-feedback H-infinity design whose closed loop is checked for
 * stability and by a frequency sweep of its norm. Also: infeasible and
 * unbounded problems are reported in the status, API misuse is refused with
 * a message, and a ~150-variable problem is timed. No physical units.
 */
#include <complex.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ives_test.h"
#include "lmi_sdp.h"

#define MAXN 64

/* Largest eigenvalue of LMI `lmi` at the current values. */
static double max_eig_of(const struct lmi_problem *p, int lmi)
{
    static double f[MAXN * MAXN], w[MAXN];
    int n = 0;
    struct ives_err err = {{0}, 0};
    if (lmi_evaluate(p, lmi, NULL, &n, &err) || n > MAXN || lmi_evaluate(p, lmi, f, &n, &err)) {
        fprintf(stderr, "evaluate LMI %d: %s\n", lmi, err.msg);
        return INFINITY;
    }
    if (LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'N', 'U', n, f, n, w) != 0)
        return INFINITY;
    return w[n - 1];
}

static void check_lmis(const struct lmi_problem *p, int nlmi, const double *margin,
                       const char *what)
{
    for (int i = 0; i < nlmi; i++) {
        double e = max_eig_of(p, i);
        CHECK(e <= -0.5 * margin[i], "%s: LMI %d max eigenvalue %.6g > -margin/2 = %.3g", what,
              i, e, -0.5 * margin[i]);
    }
}

/* ||C (jw - A)^-1 B + D|| for a single input (B, D one column), n <= 4. */
static double gain_at(int n, int nz, const double *a, const double *b, const double *c,
                      const double *d, double w)
{
    double complex m[4][5];
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++)
            m[i][j] = (i == j ? I * w : 0.0) - a[i * n + j];
        m[i][n] = b[i];
    }
    for (int k = 0; k < n; k++) { /* Gauss-Jordan with partial pivoting */
        int piv = k;
        for (int i = k + 1; i < n; i++)
            if (cabs(m[i][k]) > cabs(m[piv][k]))
                piv = i;
        for (int j = 0; j <= n; j++) {
            double complex t = m[k][j];
            m[k][j] = m[piv][j];
            m[piv][j] = t;
        }
        for (int i = 0; i < n; i++) {
            if (i == k)
                continue;
            double complex fct = m[i][k] / m[k][k];
            for (int j = k; j <= n; j++)
                m[i][j] -= fct * m[k][j];
        }
    }
    double s = 0.0;
    for (int r = 0; r < nz; r++) {
        double complex g = d ? d[r] : 0.0;
        for (int i = 0; i < n; i++)
            g += c[r * n + i] * m[i][n] / m[i][i];
        s += creal(g * conj(g));
    }
    return sqrt(s);
}

/* H-infinity norm by a log sweep 1e-3..1e3 rad/s and golden-section
 * refinement around the largest sample. */
static double hinf_sweep(int n, int nz, const double *a, const double *b, const double *c,
                         const double *d)
{
    const int np = 6000;
    double best = -1.0, wbest = 0.0;
    for (int i = 0; i <= np; i++) {
        double w = pow(10.0, -3.0 + 6.0 * i / np);
        double g = gain_at(n, nz, a, b, c, d, w);
        if (g > best) {
            best = g;
            wbest = w;
        }
    }
    double step = pow(10.0, 6.0 / np);
    double lo = wbest / step, hi = wbest * step;
    const double gr = 0.5 * (sqrt(5.0) - 1.0);
    for (int it = 0; it < 200 && hi - lo > 1e-13 * hi; it++) {
        double x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo);
        if (gain_at(n, nz, a, b, c, d, x1) > gain_at(n, nz, a, b, c, d, x2))
            hi = x2;
        else
            lo = x1;
    }
    double g = gain_at(n, nz, a, b, c, d, 0.5 * (lo + hi));
    double g0 = gain_at(n, nz, a, b, c, d, 0.0);
    return fmax(fmax(g, best), g0);
}

/* ------------------------------------------------- 1. Lyapunov */

/* min trace X s.t. A^T X + X A <= -I (margin 1), -X <= -I (margin 1). */
static struct lmi_problem *lyapunov_problem(const double *a, int *xid)
{
    struct ives_err err = {{0}, 0};
    struct lmi_problem *p = NULL;
    int n3 = 3;
    double at[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            at[i * 3 + j] = a[j * 3 + i];
    int ok = lmi_problem_create(&p, &err) == 0;
    int x = lmi_var_sym(p, 3, "X", &err);
    int l0 = lmi_new(p, 1, &n3, 1.0, &err);
    int l1 = lmi_new(p, 1, &n3, 1.0, &err);
    ok = ok && x == 0 && l0 == 0 && l1 == 1;
    ok = ok && lmi_term(p, l0, 0, 0,
                        &(struct lmi_operand){.l = {at, 3, 3}, .var = x, .scale = 1.0,
                                              .symmetrise = true}, &err) == 0;
    ok = ok && lmi_term(p, l1, 0, 0, &(struct lmi_operand){.var = x, .scale = -1.0}, &err) == 0;
    ok = ok && lmi_objective(p, x, NULL, 1.0, &err) == 0;
    CHECK(ok, "building the Lyapunov problem: %s", err.msg);
    *xid = x;
    return p;
}

static void test_lyapunov_diagonal(void)
{
    /* A = -diag(a): A^T X + X A <= -I forces X_ii >= 1/(2 a_i) and X >= I
     * forces X_ii >= 1, so the optimum is X = diag(max(1/(2a_i), 1)):
     * diag(5, 2, 1) with the X >= I bound active on the third entry. */
    const double ad[3] = {0.1, 0.25, 0.8};
    double a[9] = {0};
    for (int i = 0; i < 3; i++)
        a[i * 4] = -ad[i];
    int x;
    struct lmi_problem *p = lyapunov_problem(a, &x);
    struct lmi_result res;
    struct ives_err err = {{0}, 0};
    CHECK(lmi_solve(p, &res, &err) == 0, "solve: %s", err.msg);
    CHECK(res.status == 0, "status %d (%s)", res.status, res.status_text);
    const double *v = lmi_value(p, x);
    const double want[9] = {5, 0, 0, 0, 2, 0, 0, 0, 1};
    for (int i = 0; i < 9; i++)
        CHECK_NEAR(v[i], want[i], 1e-5, "diagonal Lyapunov X entry");
    CHECK_NEAR(res.dual_obj, 8.0, 1e-6, "dual_obj = min trace X = 5 + 2 + 1");
    CHECK_NEAR(res.dual_obj, v[0] + v[4] + v[8], 1e-9 * 8.0, "dual_obj is trace of the solution");
    CHECK_NEAR(res.primal_obj, res.dual_obj, 1e-6, "primal and dual objective agree");
    CHECK(res.rel_gap < 1e-7, "rel_gap %g", res.rel_gap);
    CHECK(res.iterations > 0 && res.iterations < 100, "iterations %d", res.iterations);
    const double margin[2] = {1.0, 1.0};
    check_lmis(p, 2, margin, "diagonal Lyapunov");
    /* The margin is met, not exceeded by much: the optimum is on the boundary. */
    CHECK(max_eig_of(p, 0) > -1.0 - 1e-5, "Lyapunov LMI active at the optimum");
    double me = 0.0, ma = 0.0;
    CHECK(lmi_max_eig(p, 1, &me, &ma, &err) == 0, "max_eig: %s", err.msg);
    CHECK_NEAR(me, -1.0, 1e-6, "lmi_max_eig of -X: -min X_ii = -1");
    CHECK_NEAR(ma, 5.0, 1e-5, "lmi_max_eig scale of -X: max X_ii = 5");
    lmi_problem_free(p);
}

static void test_lyapunov_general(void)
{
    /* For stable A the least X with A^T X + X A <= -I (in the PSD order) is
     * the solution of A^T X + X A = -I; when it is >= I it is the unique
     * minimiser of trace X. Solved here by the Kronecker system
     * (I (x) A^T + A^T (x) I) vec X = -vec I. */
    const double a[9] = {-0.2, 0.3, 0.0, -0.1, -0.3, 0.2, 0.05, 0.0, -0.25};
    double kr[81] = {0}, rhs[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            int row = i * 3 + j; /* equation for entry (i, j): sum_k A_ki X_kj + X_ik A_kj */
            for (int k = 0; k < 3; k++) {
                kr[row * 9 + k * 3 + j] += a[k * 3 + i];
                kr[row * 9 + i * 3 + k] += a[k * 3 + j];
            }
            rhs[row] = i == j ? -1.0 : 0.0;
        }
    lapack_int ipiv[9];
    CHECK(LAPACKE_dgesv(LAPACK_ROW_MAJOR, 9, 1, kr, 9, ipiv, rhs, 1) == 0, "Kronecker solve");
    double xl[9], w[3];
    memcpy(xl, rhs, sizeof xl);
    CHECK(LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'N', 'U', 3, xl, 3, w) == 0, "eig X_lyap");
    CHECK(w[0] > 1.05, "test precondition: X_lyap >= I strictly (min eig %g)", w[0]);

    int x;
    struct lmi_problem *p = lyapunov_problem(a, &x);
    struct lmi_result res;
    struct ives_err err = {{0}, 0};
    CHECK(lmi_solve(p, &res, &err) == 0, "solve: %s", err.msg);
    CHECK(res.status == 0, "status %d (%s)", res.status, res.status_text);
    const double *v = lmi_value(p, x);
    double tr = rhs[0] + rhs[4] + rhs[8];
    for (int i = 0; i < 9; i++)
        CHECK_NEAR(v[i], rhs[i], 1e-5 * tr, "general Lyapunov X entry vs Lyapunov equation");
    CHECK_NEAR(res.dual_obj, tr, 1e-6 * tr, "min trace X = trace X_lyap");
    const double margin[2] = {1.0, 1.0};
    check_lmis(p, 2, margin, "general Lyapunov");
    lmi_problem_free(p);
}

/* ---------------------------------------- 2. bounded-real lemma */

/*
 * min gamma s.t. [A^T P + P A, P B, C^T; *, -gamma, 0; *, *, -gamma] < 0,
 * P > 0, single input and output, n states. `variant` 1 states the same
 * LMI through its lower blocks (B^T P in (1,0), C in (2,0)) and splits
 * sym(A^T P) into two halves, which must give the same gamma.
 */
static double brl_gamma(int n, const double *a, const double *b, const double *c, int variant,
                        struct lmi_problem **out)
{
    struct ives_err err = {{0}, 0};
    struct lmi_problem *p = NULL;
    double at[16];
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            at[i * n + j] = a[j * n + i];
    int sizes[3] = {n, 1, 1};
    int ok = lmi_problem_create(&p, &err) == 0;
    int pv = lmi_var_sym(p, n, "P", &err);
    int g = lmi_var_sym(p, 1, "gamma", &err);
    int l0 = lmi_new(p, 3, sizes, 1e-7, &err);
    int l1 = lmi_new(p, 1, &n, 1e-7, &err);
    ok = ok && pv >= 0 && g >= 0 && l0 >= 0 && l1 >= 0;
    if (variant == 0) {
        ok = ok && lmi_term(p, l0, 0, 0,
                            &(struct lmi_operand){.l = {at, n, n}, .var = pv, .scale = 1.0,
                                                  .symmetrise = true}, &err) == 0;
        ok = ok && lmi_term(p, l0, 0, 1,
                            &(struct lmi_operand){.var = pv, .r = {b, n, 1}, .scale = 1.0},
                            &err) == 0;
        ok = ok && lmi_const(p, l0, 0, 2, c, 1.0, &err) == 0; /* C^T as a column */
        ok = ok && lmi_term(p, l0, 1, 1, &(struct lmi_operand){.var = g, .scale = -1.0}, &err) == 0;
        ok = ok && lmi_term_eye(p, l0, 2, g, -1.0, &err) == 0;
    } else {
        for (int h = 0; h < 2; h++)
            ok = ok && lmi_term(p, l0, 0, 0,
                                &(struct lmi_operand){.l = {at, n, n}, .var = pv, .scale = 0.5,
                                                      .symmetrise = true}, &err) == 0;
        ok = ok && lmi_term(p, l0, 1, 0,
                            &(struct lmi_operand){.l = {b, 1, n}, .var = pv, .scale = 1.0},
                            &err) == 0;
        ok = ok && lmi_const(p, l0, 2, 0, c, 1.0, &err) == 0; /* C as a row */
        ok = ok && lmi_term_eye(p, l0, 1, g, -1.0, &err) == 0;
        ok = ok && lmi_term(p, l0, 2, 2,
                            &(struct lmi_operand){.l = {NULL, 1, 1}, .var = g, .transpose = true,
                                                  .r = {NULL, 1, 1}, .scale = -1.0}, &err) == 0;
    }
    ok = ok && lmi_term(p, l1, 0, 0, &(struct lmi_operand){.var = pv, .scale = -1.0}, &err) == 0;
    ok = ok && lmi_objective(p, g, NULL, 1.0, &err) == 0;
    CHECK(ok, "building the BRL problem: %s", err.msg);
    struct lmi_result res;
    CHECK(lmi_solve(p, &res, &err) == 0, "solve: %s", err.msg);
    CHECK(res.status == 0, "BRL status %d (%s)", res.status, res.status_text);
    const double margin[2] = {1e-7, 1e-7};
    check_lmis(p, 2, margin, "BRL");
    double gamma = lmi_value(p, g)[0];
    CHECK_NEAR(res.dual_obj, gamma, 1e-12 * (1.0 + gamma), "dual_obj is the minimised gamma");
    *out = p;
    return gamma;
}

static void test_brl_first_order(void)
{
    const double a = -2.0, b = 1.0, c = 1.0;
    struct lmi_problem *p;
    double gamma = brl_gamma(1, &a, &b, &c, 0, &p);
    CHECK_NEAR(gamma, 0.5, 1e-4 * 0.5, "||1/(s+2)||inf = 1/2");
    lmi_problem_free(p);
}

static void test_brl_second_order(void)
{
    /* G(s) = 1/(s^2 + 2 zeta s + 1), zeta = 0.2: peak 1/(2 zeta sqrt(1 - zeta^2)). */
    const double zeta = 0.2;
    const double a[4] = {0.0, 1.0, -1.0, -2.0 * zeta}, b[2] = {0.0, 1.0}, c[2] = {1.0, 0.0};
    double sweep = hinf_sweep(2, 1, a, b, c, NULL);
    CHECK_NEAR(sweep, 1.0 / (2.0 * zeta * sqrt(1.0 - zeta * zeta)), 1e-9,
               "frequency sweep vs closed-form resonance peak");
    struct lmi_problem *p0, *p1;
    double g0 = brl_gamma(2, a, b, c, 0, &p0);
    double g1 = brl_gamma(2, a, b, c, 1, &p1);
    CHECK_NEAR(g0, sweep, 1e-4 * sweep, "BRL gamma vs swept H-infinity norm");
    CHECK_NEAR(g1, g0, 1e-6 * g0, "lower-block / split-term statement gives the same gamma");
    lmi_problem_free(p0);
    lmi_problem_free(p1);
}

/* ------------------------------ 3. state-feedback H-infinity */

static void test_state_feedback_hinf(void)
{
    /* x' = A x + B_u u + B_w w, z = [x1; u]; A is unstable. */
    const double a[4] = {0.0, 1.0, 1.0, -0.5}, bu[2] = {0.0, 1.0}, bw[2] = {0.3, 1.0};
    const double cz[4] = {1.0, 0.0, 0.0, 0.0}, dz[2] = {0.0, 1.0};
    const double czt[4] = {1.0, 0.0, 0.0, 0.0}, dzt[2] = {0.0, 1.0}; /* C^T, D^T */
    struct ives_err err = {{0}, 0};
    struct lmi_problem *p = NULL;
    int sizes[3] = {2, 1, 2}, two = 2;
    int ok = lmi_problem_create(&p, &err) == 0;
    int x = lmi_var_sym(p, 2, "X", &err);
    int w = lmi_var_full(p, 1, 2, "W", &err);
    int g = lmi_var_sym(p, 1, "gamma", &err);
    int l0 = lmi_new(p, 3, sizes, 1e-7, &err);
    int l1 = lmi_new(p, 1, &two, 1e-7, &err);
    ok = ok && x >= 0 && w >= 0 && g >= 0 && l0 >= 0 && l1 >= 0;
    /* sym(A X + B_u W) */
    ok = ok && lmi_term(p, l0, 0, 0,
                        &(struct lmi_operand){.l = {a, 2, 2}, .var = x, .scale = 1.0,
                                              .symmetrise = true}, &err) == 0;
    ok = ok && lmi_term(p, l0, 0, 0,
                        &(struct lmi_operand){.l = {bu, 2, 1}, .var = w, .scale = 1.0,
                                              .symmetrise = true}, &err) == 0;
    ok = ok && lmi_const(p, l0, 0, 1, bw, 1.0, &err) == 0;
    /* (C X + D W)^T = X C^T + W^T D^T */
    ok = ok && lmi_term(p, l0, 0, 2,
                        &(struct lmi_operand){.var = x, .r = {czt, 2, 2}, .scale = 1.0}, &err) == 0;
    ok = ok && lmi_term(p, l0, 0, 2,
                        &(struct lmi_operand){.var = w, .transpose = true, .r = {dzt, 1, 2},
                                              .scale = 1.0}, &err) == 0;
    ok = ok && lmi_term_eye(p, l0, 1, g, -1.0, &err) == 0;
    ok = ok && lmi_term_eye(p, l0, 2, g, -1.0, &err) == 0;
    ok = ok && lmi_term(p, l1, 0, 0, &(struct lmi_operand){.var = x, .scale = -1.0}, &err) == 0;
    /* Without a bound the optimum of this plant is a high-gain limit (X
     * tends to singular, K = W X^-1 to infinity, as is common in
     * state-feedback H-infinity); [-X, W^T; W, -kappa] <= 0, i.e.
     * K X K^T <= kappa, makes it attained at a finite gain. */
    const double kappa = 100.0;
    int kb_sizes[2] = {2, 1};
    int l2 = lmi_new(p, 2, kb_sizes, 1e-6, &err);
    ok = ok && l2 >= 0;
    ok = ok && lmi_term(p, l2, 0, 0, &(struct lmi_operand){.var = x, .scale = -1.0}, &err) == 0;
    ok = ok && lmi_term(p, l2, 0, 1,
                        &(struct lmi_operand){.var = w, .transpose = true, .scale = 1.0},
                        &err) == 0;
    ok = ok && lmi_const(p, l2, 1, 1, &kappa, -1.0, &err) == 0;
    ok = ok && lmi_objective(p, g, NULL, 1.0, &err) == 0;
    CHECK(ok, "building the state-feedback problem: %s", err.msg);
    struct lmi_result res;
    CHECK(lmi_solve(p, &res, &err) == 0, "solve: %s", err.msg);
    CHECK(res.status == 0, "state-feedback status %d (%s)", res.status, res.status_text);
    const double margin[3] = {1e-7, 1e-7, 1e-6};
    check_lmis(p, 3, margin, "state feedback");
    double gamma = lmi_value(p, g)[0];
    const double *xv = lmi_value(p, x), *wv = lmi_value(p, w);
    double det = xv[0] * xv[3] - xv[1] * xv[2];
    CHECK(det > 0.0 && xv[0] > 0.0, "X > 0");
    double xi[4] = {xv[3] / det, -xv[1] / det, -xv[2] / det, xv[0] / det};
    double k[2] = {wv[0] * xi[0] + wv[1] * xi[2], wv[0] * xi[1] + wv[1] * xi[3]};
    double acl[4], ccl[4];
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            acl[i * 2 + j] = a[i * 2 + j] + bu[i] * k[j];
            ccl[i * 2 + j] = cz[i * 2 + j] + dz[i] * k[j];
        }
    double wr[2], wi[2], vl[1], vr[1], acopy[4];
    memcpy(acopy, acl, sizeof acopy);
    CHECK(LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', 2, acopy, 2, wr, wi, vl, 1, vr, 1) == 0,
          "dgeev");
    CHECK(wr[0] < 0.0 && wr[1] < 0.0, "closed loop A + B_u K stable: Re %g, %g", wr[0], wr[1]);
    double kxk = k[0] * (xv[0] * k[0] + xv[1] * k[1]) + k[1] * (xv[2] * k[0] + xv[3] * k[1]);
    CHECK(kxk <= kappa * (1.0 + 1e-6), "K X K^T = %g <= kappa", kxk);
    double norm = hinf_sweep(2, 2, acl, bw, ccl, NULL);
    CHECK(norm <= gamma * (1.0 + 1e-3), "closed-loop norm %.8g <= gamma %.8g", norm, gamma);
    CHECK(norm >= gamma * 0.97, "closed-loop norm %.8g within 3%% of gamma %.8g", norm, gamma);
    printf("state feedback: gamma %.6f, closed-loop sweep %.6f, K = [%.4f %.4f], %d iterations\n",
           gamma, norm, k[0], k[1], res.iterations);
    lmi_problem_free(p);
}

/* --------------------------------- 4. infeasible / unbounded */

static void test_infeasible_and_unbounded(void)
{
    struct ives_err err = {{0}, 0};
    struct lmi_result res;
    int two = 2, one = 1;

    /* X >= I and X <= -I */
    struct lmi_problem *p = NULL;
    lmi_problem_create(&p, &err);
    int x = lmi_var_sym(p, 2, "X", &err);
    int l0 = lmi_new(p, 1, &two, 1.0, &err);
    int l1 = lmi_new(p, 1, &two, 1.0, &err);
    CHECK(lmi_term(p, l0, 0, 0, &(struct lmi_operand){.var = x, .scale = -1.0}, &err) == 0, "%s",
          err.msg);
    CHECK(lmi_term(p, l1, 0, 0, &(struct lmi_operand){.var = x, .scale = 1.0}, &err) == 0, "%s",
          err.msg);
    CHECK(lmi_objective(p, x, NULL, 1.0, &err) == 0, "%s", err.msg);
    CHECK(lmi_solve(p, &res, &err) == 0, "infeasible problem is not a usage error: %s", err.msg);
    CHECK(res.status != 0, "X >= I and X <= -I reported solvable");
    CHECK(res.status == 2, "infeasible LMIs: status %d (%s), expected 2", res.status,
          res.status_text);
    lmi_problem_free(p);

    /* min -trace X s.t. X >= 0: unbounded below */
    p = NULL;
    lmi_problem_create(&p, &err);
    x = lmi_var_sym(p, 2, "X", &err);
    l0 = lmi_new(p, 1, &two, 0.0, &err);
    CHECK(lmi_term(p, l0, 0, 0, &(struct lmi_operand){.var = x, .scale = -1.0}, &err) == 0, "%s",
          err.msg);
    CHECK(lmi_objective(p, x, NULL, -1.0, &err) == 0, "%s", err.msg);
    CHECK(lmi_solve(p, &res, &err) == 0, "unbounded problem is not a usage error: %s", err.msg);
    CHECK(res.status == 1, "unbounded objective: status %d (%s), expected 1", res.status,
          res.status_text);
    lmi_problem_free(p);

    /* a costed variable in no LMI: unbounded, found before CSDP */
    p = NULL;
    lmi_problem_create(&p, &err);
    x = lmi_var_sym(p, 1, "x", &err);
    int u = lmi_var_full(p, 1, 1, "unused", &err);
    l0 = lmi_new(p, 1, &one, 0.0, &err);
    lmi_term(p, l0, 0, 0, &(struct lmi_operand){.var = x, .scale = -1.0}, &err);
    lmi_objective(p, x, NULL, 1.0, &err);
    lmi_objective(p, u, NULL, 1.0, &err);
    CHECK(lmi_solve(p, &res, &err) == 0, "%s", err.msg);
    CHECK(res.status == 1 && isinf(res.dual_obj) && res.dual_obj < 0.0,
          "costed entry in no LMI: status %d, dual_obj %g", res.status, res.dual_obj);
    /* without the cost it is just left at 0 */
    lmi_problem_free(p);
    p = NULL;
    lmi_problem_create(&p, &err);
    x = lmi_var_sym(p, 1, "x", &err);
    u = lmi_var_full(p, 1, 1, "unused", &err);
    l0 = lmi_new(p, 1, &one, 0.0, &err);
    double minus1 = -1.0;
    lmi_term(p, l0, 0, 0, &(struct lmi_operand){.var = x, .scale = -1.0}, &err);
    lmi_const(p, l0, 0, 0, &minus1, -1.0, &err); /* 1 - x <= 0 */
    lmi_objective(p, x, NULL, 1.0, &err);
    CHECK(lmi_solve(p, &res, &err) == 0, "%s", err.msg);
    CHECK(res.status == 0, "status %d", res.status);
    CHECK_NEAR(lmi_value(p, x)[0], 1.0, 1e-6, "min x s.t. x >= 1 (size-1 DIAG block)");
    CHECK(lmi_value(p, u)[0] == 0.0, "an entry in no LMI is left at 0");
    lmi_problem_free(p);
}

/* --------------------------------------------- 5. API errors */

static void test_api_errors(void)
{
    struct ives_err err = {{0}, 0};
    struct lmi_problem *p = NULL;
    CHECK(lmi_problem_create(&p, &err) == 0, "create");
    int x = lmi_var_sym(p, 2, "X", &err);
    int w = lmi_var_full(p, 1, 2, "W", &err);
    int sizes[2] = {2, 1};
    int l0 = lmi_new(p, 2, sizes, 0.0, &err);
    double m22[4] = {1, 2, 3, 4}, col[2] = {1, 1}, nanm[4] = {1, NAN, 0, 1};

#define EXPECT_ERR(call, word) do { \
        err.msg[0] = '\0'; \
        int rc_ = (call); \
        CHECK(rc_ < 0, "%s should fail", #call); \
        CHECK(strstr(err.msg, word) != NULL, "%s: message '%s' lacks '%s'", #call, err.msg, \
              word); \
    } while (0)

    EXPECT_ERR(lmi_var_sym(p, 0, "Z", &err), "size");
    EXPECT_ERR(lmi_new(p, 0, sizes, 0.0, &err), "block");
    EXPECT_ERR(lmi_new(p, 1, sizes, NAN, &err), "margin");
    EXPECT_ERR(lmi_term(p, l0, 0, 0,
                        &(struct lmi_operand){.var = 7, .scale = 1.0, .symmetrise = true}, &err),
               "variable id 7");
    EXPECT_ERR(lmi_term(p, l0, 0, 0, NULL, &err), "operand is NULL");
    EXPECT_ERR(lmi_term(p, 3, 0, 0,
                        &(struct lmi_operand){.var = x, .scale = 1.0, .symmetrise = true}, &err),
               "LMI id 3");
    EXPECT_ERR(lmi_term(p, l0, 0, 2,
                        &(struct lmi_operand){.var = x, .scale = 1.0, .symmetrise = true}, &err),
               "block (0, 2)");
    /* X is 2x2 but block 1 is 1x1 */
    EXPECT_ERR(lmi_term(p, l0, 1, 1, &(struct lmi_operand){.var = x, .scale = 1.0}, &err),
               "identity");
    /* L must be 2 x 2 for X in block 0 */
    EXPECT_ERR(lmi_term(p, l0, 0, 0,
                        &(struct lmi_operand){.l = {col, 2, 1}, .var = x, .scale = 1.0,
                                              .symmetrise = true}, &err),
               "L is 2 x 1");
    /* W^T is 2x1: R must be 1 x 1 for block (0, 1) */
    EXPECT_ERR(lmi_term(p, l0, 0, 1,
                        &(struct lmi_operand){.var = w, .transpose = true, .r = {col, 2, 1},
                                              .scale = 1.0}, &err),
               "R is 2 x 1");
    EXPECT_ERR(lmi_term(p, l0, 0, 0,
                        &(struct lmi_operand){.l = {nanm, 2, 2}, .var = x, .scale = 1.0,
                                              .symmetrise = true}, &err),
               "L[0][1] is nan");
    EXPECT_ERR(lmi_term(p, l0, 0, 0,
                        &(struct lmi_operand){.l = {m22, 2, 2}, .var = x, .scale = NAN,
                                              .symmetrise = true}, &err), "scale");
    /* A X alone on a diagonal block is not symmetric */
    EXPECT_ERR(lmi_term(p, l0, 0, 0,
                        &(struct lmi_operand){.l = {m22, 2, 2}, .var = x, .scale = 1.0}, &err),
               "not symmetric");
    EXPECT_ERR(lmi_const(p, l0, 0, 0, nanm, 1.0, &err), "C[0][1] is nan");
    EXPECT_ERR(lmi_const(p, l0, 0, 0, m22, 1.0, &err), "not symmetric");
    EXPECT_ERR(lmi_const(p, l0, 0, 0, NULL, 1.0, &err), "NULL");
    EXPECT_ERR(lmi_objective(p, w, NULL, 1.0, &err), "trace");
    EXPECT_ERR(lmi_objective(p, x, nanm, 1.0, &err), "C[0][1] is nan");
    EXPECT_ERR(lmi_objective(p, 9, NULL, 1.0, &err), "variable id 9");
    EXPECT_ERR(lmi_set_value(p, x, nanm, &err), "[0][1] is nan");
    EXPECT_ERR(lmi_set_value(p, x, m22, &err), "asymmetric");
    EXPECT_ERR(lmi_evaluate(p, 5, NULL, NULL, &err), "LMI id 5");
    EXPECT_ERR(lmi_term_eye(p, l0, 0, x, -1.0, &err), "1 x 1");
    struct lmi_result res;
    EXPECT_ERR(lmi_solve(p, &res, &err), "no variable");
    CHECK(lmi_value(p, 42) == NULL && lmi_value(p, -1) == NULL, "lmi_value of a bad id is NULL");
#undef EXPECT_ERR

    /* lmi_evaluate at a set point: F = sym(A X) + W^T placed in (0, 1) */
    double xv[4] = {1.0, 0.5, 0.5, 2.0}, wv[2] = {3.0, -1.0};
    CHECK(lmi_set_value(p, x, xv, &err) == 0, "%s", err.msg);
    CHECK(lmi_set_value(p, w, wv, &err) == 0, "%s", err.msg);
    CHECK(lmi_term(p, l0, 0, 0,
                   &(struct lmi_operand){.l = {m22, 2, 2}, .var = x, .scale = 1.0,
                                         .symmetrise = true}, &err) == 0, "%s",
          err.msg);
    CHECK(lmi_term(p, l0, 0, 1, &(struct lmi_operand){.var = w, .transpose = true, .scale = 2.0},
                   &err) == 0, "%s",
          err.msg);
    double f[9];
    int n = 0;
    CHECK(lmi_evaluate(p, l0, f, &n, &err) == 0 && n == 3, "evaluate: %s", err.msg);
    /* A X = [1 2; 3 4][1 .5; .5 2] = [2 4.5; 5 9.5]; sym = [4 9.5; 9.5 19] */
    const double want[9] = {4.0, 9.5, 6.0, 9.5, 19.0, -2.0, 6.0, -2.0, 0.0};
    for (int i = 0; i < 9; i++)
        CHECK_NEAR(f[i], want[i], 1e-12, "evaluated F entry");
    lmi_problem_free(p);
}

/* ------------------------------------------- 6. timing */

static unsigned long long lcg_state = 12345;
static double urand(void)
{
    lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return ((double)(lcg_state >> 11) / 9007199254740992.0) * 2.0 - 1.0;
}

static void test_timing_150_vars(void)
{
    /* Three 9x9 symmetric X_i (135 scalars) and a 1x15 W (15): 150 y.
     * F = -c I + sum_i sym(L_i X_i R_i) + sym(L_w W R_w) <= -0.01 I (size 40),
     * X_i >= I (three 9x9 LMIs), min sum trace X_i. c makes X_i = 2 I,
     * W = 0 strictly feasible. */
    enum { N = 40, NX = 9, NW = 15 };
    static double l[3][N * NX], r[3][NX * N], lw[N], rw[NW * N];
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < N * NX; k++) {
            l[i][k] = urand();
            r[i][k] = urand();
        }
    for (int k = 0; k < N; k++)
        lw[k] = urand();
    for (int k = 0; k < NW * N; k++)
        rw[k] = urand();
    static double s[N * N], ev[N];
    memset(s, 0, sizeof s);
    for (int i = 0; i < 3; i++)
        for (int a = 0; a < N; a++)
            for (int b = 0; b < N; b++)
                for (int q = 0; q < NX; q++) {
                    double v = 2.0 * l[i][a * NX + q] * r[i][q * N + b];
                    s[a * N + b] += v;
                    s[b * N + a] += v;
                }
    LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'N', 'U', N, s, N, ev);
    double cshift = ev[N - 1] + 2.0;

    struct ives_err err = {{0}, 0};
    struct lmi_problem *p = NULL;
    int ok = lmi_problem_create(&p, &err) == 0;
    int xs[3], n40 = N, n9 = NX;
    for (int i = 0; i < 3; i++)
        xs[i] = lmi_var_sym(p, NX, "X_i", &err);
    int w = lmi_var_full(p, 1, NW, "W", &err);
    int big = lmi_new(p, 1, &n40, 0.01, &err);
    static double eye[N * N];
    for (int k = 0; k < N; k++)
        eye[k * N + k] = 1.0;
    ok = ok && lmi_const(p, big, 0, 0, eye, -cshift, &err) == 0;
    for (int i = 0; i < 3; i++) {
        ok = ok && lmi_term(p, big, 0, 0,
                            &(struct lmi_operand){.l = {l[i], N, NX}, .var = xs[i],
                                                  .r = {r[i], NX, N}, .scale = 1.0,
                                                  .symmetrise = true}, &err) == 0;
        int pos = lmi_new(p, 1, &n9, 1.0, &err);
        ok = ok && lmi_term(p, pos, 0, 0, &(struct lmi_operand){.var = xs[i], .scale = -1.0},
                            &err) == 0;
        ok = ok && lmi_objective(p, xs[i], NULL, 1.0, &err) == 0;
    }
    ok = ok && lmi_term(p, big, 0, 0,
                        &(struct lmi_operand){.l = {lw, N, 1}, .var = w, .r = {rw, NW, N},
                                              .scale = 1.0, .symmetrise = true}, &err) == 0;
    CHECK(ok, "building the timing problem: %s", err.msg);
    struct timespec t0, t1;
    struct lmi_result res;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    CHECK(lmi_solve(p, &res, &err) == 0, "solve: %s", err.msg);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double ms = 1e3 * (double)(t1.tv_sec - t0.tv_sec) + 1e-6 * (double)(t1.tv_nsec - t0.tv_nsec);
    CHECK(res.status == 0, "timing problem status %d (%s)", res.status, res.status_text);
    const double margin[4] = {0.01, 1.0, 1.0, 1.0};
    check_lmis(p, 4, margin, "timing problem");
    /* X_i >= I holds to CSDP's dual-feasibility tolerance, relative to ||C||. */
    CHECK(res.dual_obj >= 27.0 * (1.0 - 1e-6), "objective %.9g below the X_i >= I bound 27",
          res.dual_obj);
    printf("timing: 150 scalar variables, LMIs 40 + 3 x 9: %.1f ms, %d iterations, "
           "objective %.6f, status %d, rel_gap %.2g\n",
           ms, res.iterations, res.dual_obj, res.status, res.rel_gap);
    lmi_problem_free(p);
}

int main(void)
{
    test_lyapunov_diagonal();
    test_lyapunov_general();
    test_brl_first_order();
    test_brl_second_order();
    test_state_feedback_hinf();
    test_infeasible_and_unbounded();
    test_api_errors();
    test_timing_150_vars();
    return ives_test_finish("lmi");
}
