/*
 * loop_analysis: stability, delay margin and H-infinity norm of the
 * single-input state-feedback loop
 *   x' = A x + B_u u + B_w w,   u = K x(t - tau),   z = C x + D u.
 *  - closed-loop eigenvalues of A + B_u K (tau = 0), LAPACKE_dgeev;
 *  - loop gain L(jw) = -K (jwI - A)^-1 B_u, broken at u (LAPACKE_zgesv);
 *  - delay margin: the smallest tau > 0 with 1 + L(jw) e^{-jw tau} = 0,
 *    tau = ((arg L(jw_c) + pi) mod 2 pi) / w_c minimised over the gain
 *    crossovers |L(jw_c)| = 1;
 *  - H-infinity norm at tau = 0 of G(s) = (C + D K)(sI - A - B_u K)^-1 B_w,
 *    sup over w of its largest singular value (LAPACKE_zgesvd).
 * Definitions, algorithm and assumptions: docs/controller.md.
 * Units: w in rad/s, f in Hz, tau in s, eigenvalues in 1/s.
 */
#include "loop_analysis.h"

#include <complex.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

/* Log-grid density of both sweeps. A lightly damped pole (or zero) is
 * narrower than the 1.2 % spacing this gives, so every pole and zero in the
 * band also gets its own cluster of points (LOOP_CLUSTER_OFFSETS). */
#define LOOP_POINTS_PER_DECADE 200
/* Crossover and H-inf peak refinement: bracket width relative to w. */
#define LOOP_REFINE_REL 1e-12
/* Multiples of the pole's (or zero's) real part around its imaginary part:
 * the resonance of 1/(jw - p) has half-power width |Re p|. */
static const double loop_cluster_offsets[] = {
    0.0, -0.25, 0.25, -0.5, 0.5, -1.0, 1.0, -2.0, 2.0, -4.0, 4.0, -8.0, 8.0, -16.0, 16.0,
};
#define LOOP_N_CLUSTER ((int)(sizeof loop_cluster_offsets / sizeof loop_cluster_offsets[0]))
/* H-inf: local maxima of the sampled curve within this factor of the
 * largest sample are refined (a sharper peak can hide between samples). */
#define LOOP_PEAK_CANDIDATE_FRACTION 0.5

/* ------------------------------------------------------------ validation */

static int loop_check_array(const double *v, int rows, int cols, const char *name,
                            struct ives_err *err)
{
    for (int i = 0; i < rows; i++)
        for (int j = 0; j < cols; j++)
            if (!ives_finite(v[i * cols + j]))
                return ives_err_set(err, "loop: %s[%d][%d] = %g is not finite", name, i, j,
                                    v[i * cols + j]);
    return 0;
}

static int loop_check_system(const struct loop_system *s, struct ives_err *err)
{
    if (!s)
        return ives_err_set(err, "loop: system is NULL");
    if (s->n < 1 || s->n > LOOP_MAX_N)
        return ives_err_set(err, "loop: n = %d states is outside 1..%d", s->n, LOOP_MAX_N);
    if (s->nw < 0 || s->nw > LOOP_MAX_IO)
        return ives_err_set(err, "loop: nw = %d disturbance inputs is outside 0..%d", s->nw,
                            LOOP_MAX_IO);
    if (s->nz < 0 || s->nz > LOOP_MAX_IO)
        return ives_err_set(err, "loop: nz = %d performance outputs is outside 0..%d", s->nz,
                            LOOP_MAX_IO);
    int n = s->n;
    if (loop_check_array(s->a, n, n, "a", err) < 0 ||
        loop_check_array(s->bu, n, 1, "bu", err) < 0 ||
        loop_check_array(s->bw, n, s->nw, "bw", err) < 0 ||
        loop_check_array(s->c, s->nz, n, "c", err) < 0 ||
        loop_check_array(s->d, s->nz, 1, "d", err) < 0 ||
        loop_check_array(s->k, 1, n, "k", err) < 0)
        return -1;
    return 0;
}

/* ----------------------------------------------------------- frequencies */

/* A + B_u K, row-major. */
static void loop_closed_loop_matrix(const struct loop_system *s, double *acl)
{
    int n = s->n;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            acl[i * n + j] = s->a[i * n + j] + s->bu[i] * s->k[j];
}

/* jwI - M in column-major order, for zgesv. */
static void loop_resolvent_matrix(int n, const double *m_row, double w, double complex *out)
{
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            out[i + j * n] = (i == j ? CMPLX(0.0, w) : 0.0) - m_row[i * n + j];
}

/*
 * L(jw). Returns 0, or 1 when jwI - A is singular or the result overflows
 * (w on, or numerically on, an open-loop pole: |L| is then infinite for
 * every purpose of the crossover search).
 */
static int loop_gain_eval(const struct loop_system *s, double w, double complex *l)
{
    int n = s->n;
    double complex m[LOOP_MAX_N * LOOP_MAX_N];
    double complex x[LOOP_MAX_N];
    lapack_int ipiv[LOOP_MAX_N];
    loop_resolvent_matrix(n, s->a, w, m);
    for (int i = 0; i < n; i++)
        x[i] = s->bu[i];
    lapack_int info = LAPACKE_zgesv(LAPACK_COL_MAJOR, n, 1, m, n, ipiv, x, n);
    if (info != 0)
        return 1;
    double complex sum = 0.0;
    for (int j = 0; j < n; j++)
        sum -= s->k[j] * x[j];
    if (!isfinite(creal(sum)) || !isfinite(cimag(sum)))
        return 1;
    *l = sum;
    return 0;
}

/* log|L(jw)|, +INF at a pole; the sign says which side of |L| = 1 w is on. */
static double loop_log_gain(const struct loop_system *s, double w)
{
    double complex l;
    if (loop_gain_eval(s, w, &l) != 0)
        return INFINITY;
    double mag = cabs(l);
    if (!isfinite(mag))
        return INFINITY;
    return log(mag);
}

/*
 * sigma_max of G(jw) = Ccl (jwI - Acl)^-1 B_w, Ccl = C + D K. Returns +INF
 * when jwI - Acl is singular (a closed-loop pole on the axis).
 */
static double loop_sigma_max(const struct loop_system *s, const double *acl, const double *ccl,
                             double w)
{
    int n = s->n, nw = s->nw, nz = s->nz;
    double complex m[LOOP_MAX_N * LOOP_MAX_N];
    double complex x[LOOP_MAX_N * LOOP_MAX_IO];
    double complex g[LOOP_MAX_IO * LOOP_MAX_IO];
    lapack_int ipiv[LOOP_MAX_N];
    loop_resolvent_matrix(n, acl, w, m);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < nw; j++)
            x[i + j * n] = s->bw[i * nw + j];
    if (LAPACKE_zgesv(LAPACK_COL_MAJOR, n, nw, m, n, ipiv, x, n) != 0)
        return INFINITY;
    for (int i = 0; i < nz; i++)
        for (int j = 0; j < nw; j++) {
            double complex sum = 0.0;
            for (int q = 0; q < n; q++)
                sum += ccl[i * n + q] * x[q + j * n];
            g[i + j * nz] = sum;
        }
    double sv[LOOP_MAX_IO];
    double superb[LOOP_MAX_IO];
    double complex u_unused[1], vt_unused[1];
    if (LAPACKE_zgesvd(LAPACK_COL_MAJOR, 'N', 'N', nz, nw, g, nz, sv, u_unused, 1, vt_unused, 1,
                       superb) != 0)
        return NAN;
    return sv[0];
}

/* ------------------------------------------------------------------ grid */

static int loop_compare_double(const void *pa, const void *pb)
{
    double a = *(const double *)pa, b = *(const double *)pb;
    return (a > b) - (a < b);
}

/*
 * Log grid on [w_lo, w_hi] plus a cluster of points around every complex
 * pole or zero (re, im) whose imaginary part lies in the band, sorted and
 * without duplicates. *w is malloc'ed.
 */
static int loop_build_grid(double w_lo, double w_hi, const double *re, const double *im,
                           int n_roots, double **w_out, int *count_out, struct ives_err *err)
{
    double decades = log10(w_hi / w_lo);
    int n_log = (int)ceil(decades * LOOP_POINTS_PER_DECADE);
    if (n_log < 2)
        n_log = 2;
    size_t cap = (size_t)n_log + 1 + (size_t)n_roots * LOOP_N_CLUSTER;
    double *w = malloc(cap * sizeof *w);
    if (!w)
        return ives_err_set(err, "loop: out of memory for a %zu-point frequency grid", cap);
    int count = 0;
    for (int i = 0; i <= n_log; i++)
        w[count++] = w_lo * pow(w_hi / w_lo, (double)i / n_log);
    w[0] = w_lo;
    w[n_log] = w_hi;
    for (int r = 0; r < n_roots; r++) {
        double wd = fabs(im[r]);
        if (!(wd > 0.0) || !isfinite(wd) || !isfinite(re[r]))
            continue;
        /* an undamped root still needs a finite spread of points */
        double width = fmax(fabs(re[r]), 1e-9 * wd);
        for (int c = 0; c < LOOP_N_CLUSTER; c++) {
            double wc = wd + loop_cluster_offsets[c] * width;
            if (wc > w_lo && wc < w_hi)
                w[count++] = wc;
        }
    }
    qsort(w, (size_t)count, sizeof *w, loop_compare_double);
    int unique = 1;
    for (int i = 1; i < count; i++)
        if (w[i] > w[unique - 1])
            w[unique++] = w[i];
    *w_out = w;
    *count_out = unique;
    return 0;
}

/*
 * Invariant zeros of L: the finite generalised eigenvalues of the pencil
 * ([A B_u; K 0], [I 0; 0 0]), since det[A - sI, B_u; K, 0] =
 * det(A - sI) K (sI - A)^-1 B_u. They only place extra grid points (narrow
 * anti-resonances), so a failure just leaves none.
 */
static int loop_gain_zeros(const struct loop_system *s, double *re, double *im)
{
    int n = s->n, m = n + 1;
    double pa[(LOOP_MAX_N + 1) * (LOOP_MAX_N + 1)];
    double pb[(LOOP_MAX_N + 1) * (LOOP_MAX_N + 1)];
    double ar[LOOP_MAX_N + 1], ai[LOOP_MAX_N + 1], beta[LOOP_MAX_N + 1];
    memset(pa, 0, sizeof pa);
    memset(pb, 0, sizeof pb);
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++)
            pa[i * m + j] = s->a[i * n + j];
        pa[i * m + n] = s->bu[i];
        pa[n * m + i] = s->k[i];
        pb[i * m + i] = 1.0;
    }
    if (LAPACKE_dggev(LAPACK_ROW_MAJOR, 'N', 'N', m, pa, m, pb, m, ar, ai, beta, NULL, 1, NULL,
                      1) != 0)
        return 0;
    int count = 0;
    for (int i = 0; i < m; i++) {
        double scale = fabs(ar[i]) + fabs(ai[i]);
        if (!(fabs(beta[i]) > 1e-13 * scale) || beta[i] == 0.0)
            continue; /* infinite eigenvalue: no finite zero */
        re[count] = ar[i] / beta[i];
        im[count] = ai[i] / beta[i];
        count++;
    }
    return count;
}

/* ------------------------------------------------------------ public API */

int loop_closed_loop_eigs(const struct loop_system *s, double *re, double *im,
                          struct ives_err *err)
{
    if (loop_check_system(s, err) < 0)
        return -1;
    if (!re || !im)
        return ives_err_set(err, "loop: eigenvalue output arrays are NULL");
    double acl[LOOP_MAX_N * LOOP_MAX_N];
    loop_closed_loop_matrix(s, acl);
    lapack_int info = LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', s->n, acl, s->n, re, im, NULL, 1,
                                    NULL, 1);
    if (info != 0)
        return ives_err_set(err, "loop: eigenvalues of A + B_u K: dgeev info %d%s", (int)info,
                            info > 0 ? " (QR iteration did not converge)" : "");
    return 0;
}

int loop_gain(const struct loop_system *s, double w, double *re, double *im,
              struct ives_err *err)
{
    if (loop_check_system(s, err) < 0)
        return -1;
    if (!ives_finite(w))
        return ives_err_set(err, "loop: gain frequency w = %g rad/s is not finite", w);
    if (!re || !im)
        return ives_err_set(err, "loop: gain output pointers are NULL");
    double complex l;
    if (loop_gain_eval(s, w, &l) != 0)
        return ives_err_set(err,
                            "loop: L(jw) is infinite at w = %g rad/s (jwI - A singular: an "
                            "open-loop pole on the imaginary axis)",
                            w);
    *re = creal(l);
    *im = cimag(l);
    return 0;
}

/* ||M||_F, a bound on the 2-norm; +INF on overflow. */
static double loop_frobenius(const double *v, int count)
{
    double sum = 0.0;
    for (int i = 0; i < count; i++)
        sum += v[i] * v[i];
    return sqrt(sum);
}

/* Smallest delay at which 1 + L e^{-jw tau} = 0 at crossover w (|L(jw)| = 1). */
static double loop_crossover_delay(const struct loop_system *s, double w)
{
    double complex l;
    if (loop_gain_eval(s, w, &l) != 0)
        return INFINITY;
    double phi = fmod(carg(l) + M_PI, 2.0 * M_PI);
    if (phi < 0.0)
        phi += 2.0 * M_PI;
    if (phi >= 2.0 * M_PI)
        phi -= 2.0 * M_PI;
    return phi / w;
}

/* Every gain crossover on the grid, refined by bisection (in log w) on
 * the sign of log|L|; the smallest delay over them. */
static void loop_delay_margin(const struct loop_system *s, const double *w, int count,
                              struct loop_report *r)
{
    double f_prev = loop_log_gain(s, w[0]);
    for (int i = 1; i < count; i++) {
        double f_next = loop_log_gain(s, w[i]);
        if ((f_prev > 0.0) != (f_next > 0.0)) {
            double lo = w[i - 1], hi = w[i];
            bool lo_above = f_prev > 0.0;
            while (hi - lo > LOOP_REFINE_REL * hi) {
                double mid = sqrt(lo * hi);
                if (!(mid > lo && mid < hi))
                    break;
                if ((loop_log_gain(s, mid) > 0.0) == lo_above)
                    lo = mid;
                else
                    hi = mid;
            }
            double wc = sqrt(lo * hi);
            double tau = loop_crossover_delay(s, wc);
            r->n_crossovers++;
            if (tau < r->delay_margin_s) {
                r->delay_margin_s = tau;
                r->crossover_hz = wc / (2.0 * M_PI);
            }
        }
        f_prev = f_next;
    }
}

/* Golden-section search for the maximum of sigma_max on [a, b]. */
static void loop_refine_peak(const struct loop_system *s, const double *acl, const double *ccl,
                             double a, double b, double *best_w, double *best_g)
{
    const double inv_phi = 0.61803398874989484820;
    double x1 = b - inv_phi * (b - a), x2 = a + inv_phi * (b - a);
    double g1 = loop_sigma_max(s, acl, ccl, x1), g2 = loop_sigma_max(s, acl, ccl, x2);
    while (b - a > LOOP_REFINE_REL * b) {
        if (g1 >= g2) {
            b = x2;
            x2 = x1;
            g2 = g1;
            x1 = b - inv_phi * (b - a);
            g1 = loop_sigma_max(s, acl, ccl, x1);
        } else {
            a = x1;
            x1 = x2;
            g1 = g2;
            x2 = a + inv_phi * (b - a);
            g2 = loop_sigma_max(s, acl, ccl, x2);
        }
        if (!(x1 > a && x2 < b && x1 <= x2))
            break; /* bracket at machine resolution */
    }
    if (g1 > *best_g) {
        *best_g = g1;
        *best_w = x1;
    }
    if (g2 > *best_g) {
        *best_g = g2;
        *best_w = x2;
    }
}

static int loop_hinf(const struct loop_system *s, const double *acl, const double *eig_re,
                     const double *eig_im, double w_lo, double w_hi, struct loop_report *r,
                     struct ives_err *err)
{
    int n = s->n;
    if (s->nw == 0 || s->nz == 0) {
        r->hinf_norm = 0.0;
        r->hinf_peak_hz = NAN;
        return 0;
    }
    double ccl[LOOP_MAX_IO * LOOP_MAX_N];
    for (int i = 0; i < s->nz; i++)
        for (int j = 0; j < n; j++)
            ccl[i * n + j] = s->c[i * n + j] + s->d[i] * s->k[j];

    double *w = NULL;
    int count = 0;
    if (loop_build_grid(w_lo, w_hi, eig_re, eig_im, n, &w, &count, err) < 0)
        return -1;
    double *g = malloc((size_t)count * sizeof *g);
    if (!g) {
        ives_err_set(err, "loop: out of memory for the H-inf sweep");
        goto out_free_w;
    }
    double g_max = 0.0;
    for (int i = 0; i < count; i++) {
        g[i] = loop_sigma_max(s, acl, ccl, w[i]);
        if (isnan(g[i])) {
            ives_err_set(err, "loop: singular values of G(jw) at w = %g rad/s: zgesvd failed",
                         w[i]);
            goto out_free_g;
        }
        if (g[i] > g_max)
            g_max = g[i];
    }
    double best_g = loop_sigma_max(s, acl, ccl, 0.0); /* DC */
    double best_w = 0.0;
    for (int i = 0; i < count; i++) {
        bool left_ok = i == 0 || g[i] >= g[i - 1];
        bool right_ok = i == count - 1 || g[i] >= g[i + 1];
        if (!left_ok || !right_ok || g[i] < LOOP_PEAK_CANDIDATE_FRACTION * g_max)
            continue;
        if (g[i] > best_g) {
            best_g = g[i];
            best_w = w[i];
        }
        double a = w[i > 0 ? i - 1 : i], b = w[i < count - 1 ? i + 1 : i];
        if (b > a)
            loop_refine_peak(s, acl, ccl, a, b, &best_w, &best_g);
    }
    r->hinf_norm = best_g;
    r->hinf_peak_hz = best_w / (2.0 * M_PI);
    free(g);
    free(w);
    return 0;

out_free_g:
    free(g);
out_free_w:
    free(w);
    return -1;
}

static int loop_analyse_parts(const struct loop_system *s, double f_min_hz, double f_max_hz, bool hinf,
                              struct loop_report *r, struct ives_err *err)
{
    if (loop_check_system(s, err) < 0)
        return -1;
    if (!r)
        return ives_err_set(err, "loop: report pointer is NULL");
    if (!ives_finite(f_min_hz) || !ives_finite(f_max_hz) || !(f_min_hz > 0.0) ||
        !(f_max_hz > f_min_hz))
        return ives_err_set(err,
                            "loop: frequency band f_min_hz = %g .. f_max_hz = %g must be finite "
                            "with 0 < f_min_hz < f_max_hz",
                            f_min_hz, f_max_hz);
    int n = s->n;
    double w_lo = 2.0 * M_PI * f_min_hz, w_hi = 2.0 * M_PI * f_max_hz;

    *r = (struct loop_report){
        .closed_loop_stable = false,
        .max_real_eig = NAN,
        .delay_margin_s = 0.0,
        .crossover_hz = NAN,
        .n_crossovers = 0,
        .hinf_norm = INFINITY,
        .hinf_peak_hz = NAN,
        .gain_at_f_min = NAN,
        .search_f_max_hz = f_max_hz,
    };

    double eig_re[LOOP_MAX_N], eig_im[LOOP_MAX_N];
    if (loop_closed_loop_eigs(s, eig_re, eig_im, err) < 0)
        return -1;
    double acl[LOOP_MAX_N * LOOP_MAX_N];
    loop_closed_loop_matrix(s, acl);
    double max_re = -INFINITY;
    for (int i = 0; i < n; i++)
        max_re = fmax(max_re, eig_re[i]);
    r->max_real_eig = max_re;
    /* dgeev's backward error is ~eps ||Acl||: an eigenvalue at 0 (an
     * uncontrolled free mode) can come out a few ulps negative. */
    double acl_norm = loop_frobenius(acl, n * n);
    r->closed_loop_stable = max_re < -64.0 * DBL_EPSILON * acl_norm;

    double l_lo = loop_log_gain(s, w_lo);
    r->gain_at_f_min = exp(l_lo);
    if (!r->closed_loop_stable)
        return 0; /* margin 0, H-inf +INF: already in *r */

    /* |L(jw)| <= ||K|| ||B_u|| / (w - ||A||) for w > ||A||, so no crossover
     * lies above w_bound; search up to it when |L(f_max)| > 1 shows that a
     * crossover lies above the band. */
    double w_search = w_hi;
    if (loop_log_gain(s, w_hi) > 0.0) {
        double w_bound = loop_frobenius(s->a, n * n) +
                         loop_frobenius(s->k, n) * loop_frobenius(s->bu, n);
        w_bound *= 1.01;
        if (!isfinite(w_bound))
            return ives_err_set(err, "loop: ||A|| + ||K|| ||B_u|| overflows; cannot bound the "
                                     "gain crossovers");
        if (w_bound > w_search)
            w_search = w_bound;
    }
    r->search_f_max_hz = w_search > w_hi ? w_search / (2.0 * M_PI) : f_max_hz;

    /* grid points around the open-loop poles (resonances of |L|) and the
     * zeros of L (anti-resonances), which the log grid alone can step over */
    double root_re[2 * LOOP_MAX_N + 1], root_im[2 * LOOP_MAX_N + 1];
    double a_copy[LOOP_MAX_N * LOOP_MAX_N];
    memcpy(a_copy, s->a, sizeof(double) * (size_t)(n * n));
    int n_roots = 0;
    if (LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'N', n, a_copy, n, root_re, root_im, NULL, 1, NULL,
                      1) == 0)
        n_roots = n;
    n_roots += loop_gain_zeros(s, root_re + n_roots, root_im + n_roots);

    double *w = NULL;
    int count = 0;
    if (loop_build_grid(w_lo, w_search, root_re, root_im, n_roots, &w, &count, err) < 0)
        return -1;
    r->delay_margin_s = INFINITY;
    loop_delay_margin(s, w, count, r);
    free(w);

    if (!hinf) {
        r->hinf_norm = NAN;
        return 0;
    }
    return loop_hinf(s, acl, eig_re, eig_im, w_lo, w_hi, r, err);
}

int loop_analyse(const struct loop_system *s, double f_min_hz, double f_max_hz,
                 struct loop_report *r, struct ives_err *err)
{
    return loop_analyse_parts(s, f_min_hz, f_max_hz, true, r, err);
}

int loop_analyse_margin(const struct loop_system *s, double f_min_hz, double f_max_hz,
                        struct loop_report *r, struct ives_err *err)
{
    return loop_analyse_parts(s, f_min_hz, f_max_hz, false, r, err);
}
