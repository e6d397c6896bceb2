/*
 * synth_model: H-infinity state feedback for the ASS+DVAS quarter car from the
 * paper's LMIs (eqs. 31-34), solved with CSDP (see synth_model.h and
 * docs/controller.md for the derivation). The LMIs are posed on a balanced
 * copy of the design model (x = D x~, D diagonal from LAPACK's dgebal), since
 * eq. 23 mixes entries from 1 to 1e6; the gain is mapped back, K = K~ D^-1.
 */
#include "synth_model.h"

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "plant_model.h"
#include "tire_model.h"

#define N SYNTH_N
#define NR SYNTH_NR

static int synth_contact_slopes(const struct ives_scenario *s, double *k_contact, double *c_contact,
                                struct ives_err *err);

int synth_design_model(const struct ives_scenario *s, struct synth_design *d, struct ives_err *err)
{
    memset(d, 0, sizeof *d);
    plant_eq23_matrices(&s->plant, d->a, d->bw, d->bu);
    /* z1 = [z''_s, z_ms - z_mr]: the body row of eq. 23 and the ECC state */
    for (int j = 0; j < N; j++)
        d->c1[0 * N + j] = d->a[0 * N + j];
    d->d1[0] = d->bu[0];
    d->c1[1 * N + 6] = 1.0;
    /* z2 = [(z_ax - z_s)/z1_max, (z_ax - z_t)/z2_max, u/u_max] (eq. 26) */
    d->c2[0 * N + 5] = 1.0 / s->controller.z1_max_m;
    d->c2[1 * N + 8] = 1.0 / s->controller.z2_max_m;
    d->d2[2] = 1.0 / s->controller.u_max_n;

    /* x_r = [zd_s - zd_ax, zd_mr - zd_ax, zd_ms - zd_ax, zd_t - zd_ax, the four deflections];
     * the right inverse puts zd_ax = 0 */
    static const int vel[4] = {0, 1, 2, 4};
    for (int i = 0; i < 4; i++) {
        d->s[i * N + vel[i]] = 1.0;
        d->s[i * N + 3] = -1.0;
        d->s_pinv[vel[i] * NR + i] = 1.0;
    }
    for (int i = 0; i < 4; i++) {
        d->s[(4 + i) * N + 5 + i] = 1.0;
        d->s_pinv[(5 + i) * NR + 4 + i] = 1.0;
    }
    double sa[NR * N];
    for (int i = 0; i < NR; i++)
        for (int j = 0; j < N; j++) {
            sa[i * N + j] = 0.0;
            for (int k = 0; k < N; k++)
                sa[i * N + j] += d->s[i * N + k] * d->a[k * N + j];
        }
    for (int i = 0; i < NR; i++) {
        for (int j = 0; j < NR; j++) {
            double v = 0.0;
            for (int k = 0; k < N; k++)
                v += sa[i * N + k] * d->s_pinv[k * NR + j];
            d->ar[i * NR + j] = v;
        }
        double bu = 0.0, bw0 = 0.0, bw1 = 0.0;
        for (int k = 0; k < N; k++) {
            bu += d->s[i * N + k] * d->bu[k];
            bw0 += d->s[i * N + k] * d->bw[k * SYNTH_NW + 0];
            bw1 += d->s[i * N + k] * d->bw[k * SYNTH_NW + 1];
        }
        d->bur[i] = bu;
        d->bwr[i * SYNTH_NW + 0] = bw0;
        d->bwr[i * SYNTH_NW + 1] = bw1;
    }
    for (int r = 0; r < SYNTH_NZ1; r++)
        for (int j = 0; j < NR; j++) {
            double v = 0.0;
            for (int k = 0; k < N; k++)
                v += d->c1[r * N + k] * d->s_pinv[k * NR + j];
            d->c1r[r * NR + j] = v;
        }
    for (int r = 0; r < SYNTH_NZ2; r++)
        for (int j = 0; j < NR; j++) {
            double v = 0.0;
            for (int k = 0; k < N; k++)
                v += d->c2[r * N + k] * d->s_pinv[k * NR + j];
            d->c2r[r * NR + j] = v;
        }

    /* the synthesis model: x_c = [x, z_t - z_r], w_c = [z_r', F_u]; the
     * contact force deviation -k (z_t - z_r) - c (z_t' - z_r') enters through
     * B_w's first column */
    if (synth_contact_slopes(s, &d->k_contact, &d->c_contact, err) < 0)
        return -1;
    const int nc = SYNTH_NP;
    for (int i = 0; i < N; i++) {
        for (int j = 0; j < N; j++)
            d->ac[i * nc + j] = d->a[i * N + j];
        d->ac[i * nc + 4] -= d->c_contact * d->bw[i * SYNTH_NW + 0];
        d->ac[i * nc + 9] = -d->k_contact * d->bw[i * SYNTH_NW + 0];
        d->buc[i] = d->bu[i];
        d->bwc[i * SYNTH_NW + 0] = d->c_contact * d->bw[i * SYNTH_NW + 0];
        d->bwc[i * SYNTH_NW + 1] = d->bw[i * SYNTH_NW + 1];
    }
    d->ac[9 * nc + 4] = 1.0;       /* (z_t - z_r)' = z_t' - z_r' */
    d->bwc[9 * SYNTH_NW + 0] = -1.0;
    for (int r = 0; r < SYNTH_NZ1; r++)
        for (int j = 0; j < N; j++)
            d->c1c[r * nc + j] = d->c1[r * N + j];
    for (int r = 0; r < SYNTH_NZ2; r++)
        for (int j = 0; j < N; j++)
            d->c2c[r * nc + j] = d->c2[r * N + j];
    return 0;
}

void synth_design_loop(const struct synth_design *d, const double k[SYNTH_N], struct loop_system *ls)
{
    memset(ls, 0, sizeof *ls);
    ls->n = NR;
    ls->nw = SYNTH_NW;
    ls->nz = SYNTH_NZ1;
    memcpy(ls->a, d->ar, sizeof d->ar);
    memcpy(ls->bu, d->bur, sizeof d->bur);
    memcpy(ls->bw, d->bwr, sizeof d->bwr);
    memcpy(ls->c, d->c1r, sizeof d->c1r);
    memcpy(ls->d, d->d1, sizeof d->d1);
    for (int j = 0; j < NR; j++) {
        double v = 0.0;
        for (int i = 0; i < N; i++)
            v += k[i] * d->s_pinv[i * NR + j];
        ls->k[j] = v;
    }
}

/* Contact slopes at static equilibrium on a level road at the set speed. */
static int synth_contact_slopes(const struct ives_scenario *s, double *k_contact, double *c_contact,
                                struct ives_err *err)
{
    double load = ives_static_load(s, PLANT_ASS_DVAS);
    double omega0 = s->run.speed_mps / s->wheel.r_t;
    struct tire_model *tm = NULL;
    if (tire_model_create(&tm, &s->tire, s->plant.k_t, s->wheel.r_t, load, omega0, err) < 0)
        return -1;
    struct ives_road_window *flat = calloc(1, sizeof *flat);
    if (!flat) {
        tire_model_free(tm);
        return ives_err_set(err, "synth: out of memory");
    }
    flat->dx_m = s->road.dx_m;
    flat->count = 201;
    flat->x0_m = -100.0 * flat->dx_m;
    struct tire_contact_input in = {.x_m = 0.0, .z_t_m = 0.0, .zdot_t_mps = 0.0,
                                    .v_mps = s->run.speed_mps, .omega_radps = omega0};
    double fz = 0.0, dfz = 0.0, dfzd = 0.0;
    int rc = tire_vertical_force(tm, &in, flat, &fz, &dfz, &dfzd, NULL, err);
    free(flat);
    tire_model_free(tm);
    if (rc < 0)
        return -1;
    *k_contact = -dfz;
    *c_contact = -dfzd;
    return 0;
}

void synth_plant_loop(const struct synth_design *d, const double k[SYNTH_N], struct loop_system *ls)
{
    const int nc = SYNTH_NP;
    memset(ls, 0, sizeof *ls);
    ls->n = nc;
    ls->nw = SYNTH_NW;
    ls->nz = SYNTH_NZ1;
    memcpy(ls->a, d->ac, sizeof d->ac);
    memcpy(ls->bu, d->buc, sizeof d->buc);
    memcpy(ls->bw, d->bwc, sizeof d->bwc);
    memcpy(ls->c, d->c1c, sizeof d->c1c);
    memcpy(ls->d, d->d1, sizeof d->d1);
    for (int j = 0; j < N; j++)
        ls->k[j] = k[j];
    ls->k[nc - 1] = 0.0;
}

/* ---------------------------------------------------------------- scaling */

#define NC SYNTH_NP   /* the synthesis model: eq. 22 state plus the contact deflection */

struct synth_scaled {
    double a[NC * NC], bw[NC * SYNTH_NW], bu[NC], c1[SYNTH_NZ1 * NC], d1[SYNTH_NZ1];
    double c2[SYNTH_NZ2 * NC], d2[SYNTH_NZ2];
    double at[NC * NC];      /* A~^T */
    double scale[NC];        /* x_c = diag(scale) x~ */
    double e1[NC * N];       /* [I_9; 0]: X = E1 X11 E1^T + e10 x22 e10^T */
    double e1t[N * NC];
    double e10[NC];
    bool structured;         /* X = blkdiag(X11, x22), W = [W1, 0]; else X, W full */
};

/*
 * The synthesis model in the coordinates x^ = T^-1 x_c, T = [I 0; alpha^T 1]
 * (alpha == NULL: T = I), balanced by dgebal: A~ = D^-1 T^-1 A T D.
 * A block-diagonal X^ in these coordinates is X = T X^ T^T, whose coupling
 * between the eq. 22 state and the contact deflection is X11 alpha.
 */
static int synth_balance(const struct synth_design *d, const double *alpha, struct synth_scaled *sc,
                         struct ives_err *err)
{
    double a[NC * NC], bw[NC * SYNTH_NW], bu[NC], c1[SYNTH_NZ1 * NC], c2[SYNTH_NZ2 * NC];
    memcpy(a, d->ac, sizeof a);
    memcpy(bw, d->bwc, sizeof bw);
    memcpy(bu, d->buc, sizeof bu);
    memcpy(c1, d->c1c, sizeof c1);
    memcpy(c2, d->c2c, sizeof c2);
    if (alpha) {
        /* A T: column j < 9 gains alpha_j times column 9; T^-1 M: row 9 loses alpha^T rows 0..8 */
        for (int i = 0; i < NC; i++)
            for (int j = 0; j < N; j++)
                a[i * NC + j] += alpha[j] * a[i * NC + N];
        for (int r = 0; r < SYNTH_NZ1; r++)
            for (int j = 0; j < N; j++)
                c1[r * NC + j] += alpha[j] * c1[r * NC + N];
        for (int r = 0; r < SYNTH_NZ2; r++)
            for (int j = 0; j < N; j++)
                c2[r * NC + j] += alpha[j] * c2[r * NC + N];
        for (int j = 0; j < NC; j++) {
            double v = 0.0;
            for (int i = 0; i < N; i++)
                v += alpha[i] * a[i * NC + j];
            a[N * NC + j] -= v;
        }
        for (int k = 0; k < SYNTH_NW; k++) {
            double v = 0.0;
            for (int i = 0; i < N; i++)
                v += alpha[i] * bw[i * SYNTH_NW + k];
            bw[N * SYNTH_NW + k] -= v;
        }
        double v = 0.0;
        for (int i = 0; i < N; i++)
            v += alpha[i] * bu[i];
        bu[N] -= v;
    }
    lapack_int ilo, ihi;
    double scale[NC];
    lapack_int info = LAPACKE_dgebal(LAPACK_ROW_MAJOR, 'S', NC, a, NC, &ilo, &ihi, scale);
    if (info != 0)
        return ives_err_set(err, "synth: LAPACKE_dgebal failed (%d)", (int)info);
    memset(sc, 0, sizeof *sc);
    memcpy(sc->a, a, sizeof a);
    memcpy(sc->scale, scale, sizeof scale);
    for (int i = 0; i < NC; i++) {
        for (int j = 0; j < SYNTH_NW; j++)
            sc->bw[i * SYNTH_NW + j] = bw[i * SYNTH_NW + j] / scale[i];
        sc->bu[i] = bu[i] / scale[i];
        for (int j = 0; j < NC; j++)
            sc->at[j * NC + i] = sc->a[i * NC + j];
    }
    for (int i = 0; i < SYNTH_NZ1; i++) {
        for (int j = 0; j < NC; j++)
            sc->c1[i * NC + j] = c1[i * NC + j] * scale[j];
        sc->d1[i] = d->d1[i];
    }
    for (int i = 0; i < SYNTH_NZ2; i++) {
        for (int j = 0; j < NC; j++)
            sc->c2[i * NC + j] = c2[i * NC + j] * scale[j];
        sc->d2[i] = d->d2[i];
    }
    sc->structured = alpha != NULL;
    for (int i = 0; i < N; i++) {
        sc->e1[i * N + i] = 1.0;
        sc->e1t[i * NC + i] = 1.0;
    }
    sc->e10[NC - 1] = 1.0;
    return 0;
}

/*
 * The structured variables: X = blkdiag(X11, x22), W = [W1, 0], so that
 * K = W X^-1 = [W1 X11^-1, 0] feeds back only the eq. 22 state, which is all
 * the controller has. A product L X R becomes L E1 X11 E1^T R + L e10 x22 e10^T R.
 */
struct synth_vars {
    int x11, x22, w1;
};

static int synth_mul(const double *a, int ar, int ac, const double *b, int bc, double *out)
{
    for (int i = 0; i < ar; i++)
        for (int j = 0; j < bc; j++) {
            double v = 0.0;
            for (int k = 0; k < ac; k++)
                v += a[i * ac + k] * b[k * bc + j];
            out[i * bc + j] = v;
        }
    return 0;
}

/* op on the full X (NC x NC) in balanced coordinates: scale * L X R (+ its
 * transpose when symmetrise), L lr x NC, R NC x rc, either may be the
 * identity. op->var and op->transpose are not read: X is symmetric, and its
 * variables depend on the step (X, or X11 and x22 for X = blkdiag(X11, x22),
 * i.e. L E1 X11 E1^T R + L e10 x22 e10^T R). */
static int synth_term_x(struct lmi_problem *p, int l, int bi, int bj, const struct lmi_operand *op,
                        const struct synth_vars *v, const struct synth_scaled *sc, struct ives_err *err)
{
    struct lmi_operand o = *op;
    o.var = v->x11;
    o.transpose = false;
    if (!sc->structured)
        return lmi_term(p, l, bi, bj, &o, err);
    const double *lm = op->l.m, *rm = op->r.m;
    int lr = lm ? op->l.rows : NC, rc = rm ? op->r.cols : NC;
    double le1[NC * N], e1tr[N * NC * 2 > N * SYNTH_NZ2 ? N * NC : N * SYNTH_NZ2];
    double le10[NC], e10tr[NC];
    if (lm) {
        synth_mul(lm, lr, NC, sc->e1, N, le1);
        for (int i = 0; i < lr; i++)
            le10[i] = lm[i * NC + NC - 1];
    } else {
        memcpy(le1, sc->e1, sizeof(double) * NC * N);
        memcpy(le10, sc->e10, sizeof(double) * NC);
    }
    if (rm) {
        synth_mul(sc->e1t, N, NC, rm, rc, e1tr);
        for (int j = 0; j < rc; j++)
            e10tr[j] = rm[(NC - 1) * rc + j];
    } else {
        memcpy(e1tr, sc->e1t, sizeof(double) * N * NC);
        memcpy(e10tr, sc->e10, sizeof(double) * NC);
    }
    o.l = (struct lmi_factor){le1, lr, N};
    o.r = (struct lmi_factor){e1tr, N, rc};
    if (lmi_term(p, l, bi, bj, &o, err) < 0)
        return -1;
    o.var = v->x22;
    o.l = (struct lmi_factor){le10, lr, 1};
    o.r = (struct lmi_factor){e10tr, 1, rc};
    if (lmi_term(p, l, bi, bj, &o, err) < 0)
        return -1;
    return 0;
}

/* op on the full W = [W1, 0] (1 x NC) in balanced coordinates: scale * L W R,
 * L lr x 1, R NC x rc or the identity; transpose: scale * L W^T R, L lr x NC
 * or the identity, R 1 x rc. op->var is not read (W, or W1). */
static int synth_term_w(struct lmi_problem *p, int l, int bi, int bj, const struct lmi_operand *op,
                        const struct synth_vars *v, const struct synth_scaled *sc, struct ives_err *err)
{
    struct lmi_operand o = *op;
    o.var = v->w1;
    if (!sc->structured)
        return lmi_term(p, l, bi, bj, &o, err);
    if (!op->transpose) {
        /* L (lr x 1) W1 (1 x 9) E1^T R */
        double e1tr[N * NC];
        int rc = NC;
        if (op->r.m) {
            rc = op->r.cols;
            synth_mul(sc->e1t, N, NC, op->r.m, rc, e1tr);
        } else {
            memcpy(e1tr, sc->e1t, sizeof e1tr);
        }
        o.r = (struct lmi_factor){e1tr, N, rc};
        return lmi_term(p, l, bi, bj, &o, err);
    }
    /* L E1 W1^T R, with L lr x NC (or identity) and R 1 x rc */
    double le1[NC * N];
    int lr = NC;
    if (op->l.m) {
        lr = op->l.rows;
        synth_mul(op->l.m, lr, NC, sc->e1, N, le1);
    } else {
        memcpy(le1, sc->e1, sizeof le1);
    }
    o.l = (struct lmi_factor){le1, lr, N};
    return lmi_term(p, l, bi, bj, &o, err);
}

static int synth_make_vars(struct lmi_problem *p, const struct synth_scaled *sc, struct synth_vars *v,
                           struct ives_err *err)
{
    if (!sc->structured) {
        v->x11 = lmi_var_sym(p, NC, "X", err);
        v->x22 = -1;
        v->w1 = lmi_var_full(p, 1, NC, "W", err);
        return v->x11 < 0 || v->w1 < 0 ? -1 : 0;
    }
    v->x11 = lmi_var_sym(p, N, "X11", err);
    v->x22 = lmi_var_sym(p, 1, "x22", err);
    v->w1 = lmi_var_full(p, 1, N, "W1", err);
    return v->x11 < 0 || v->x22 < 0 || v->w1 < 0 ? -1 : 0;
}

/* From an unstructured solution: alpha = X11^-1 X12 in the unbalanced
 * coordinates (X = D X~ D), the coupling that the structured step keeps. */
static int synth_alpha(const struct lmi_problem *p, const struct synth_vars *v, const struct synth_scaled *sc,
                       double alpha[N], struct ives_err *err)
{
    const double *xt = lmi_value(p, v->x11);
    double x11[N * N], x12[N];
    for (int i = 0; i < N; i++) {
        for (int j = 0; j < N; j++)
            x11[i * N + j] = sc->scale[i] * xt[i * NC + j] * sc->scale[j];
        x12[i] = sc->scale[i] * xt[i * NC + N] * sc->scale[N];
    }
    lapack_int ipiv[N];
    lapack_int info = LAPACKE_dgesv(LAPACK_ROW_MAJOR, N, 1, x11, N, ipiv, x12, 1);
    if (info != 0)
        return ives_err_set(err, "synth: X11 of the unstructured step is singular (%d)", (int)info);
    memcpy(alpha, x12, sizeof x12);
    return 0;
}

/* K~ = W X^-1 = [W1 X11^-1, 0] in balanced coordinates; K = K~ D^-1 on the eq. 22 part. */
static int synth_gain(const struct lmi_problem *p, const struct synth_vars *v, const struct synth_scaled *sc,
                      double k[N], struct ives_err *err)
{
    double x[N * N], w[N];
    memcpy(x, lmi_value(p, v->x11), sizeof x);
    memcpy(w, lmi_value(p, v->w1), sizeof w);
    lapack_int ipiv[N];
    lapack_int info = LAPACKE_dgesv(LAPACK_ROW_MAJOR, N, 1, x, N, ipiv, w, 1);
    if (info != 0)
        return ives_err_set(err, "synth: X11 is singular (LAPACKE_dgesv %d)", (int)info);
    for (int j = 0; j < N; j++)
        k[j] = w[j] / sc->scale[j];
    return 0;
}

/* The largest eigenvalue over the problem's first n_lmi LMIs at the solved
 * point, from F assembled by lmi_evaluate and LAPACKE's dsyev: an
 * independent check that the solver's answer satisfies its LMIs. */
static int synth_worst_eig(const struct lmi_problem *p, int n_lmi, double *worst, struct ives_err *err)
{
    *worst = -INFINITY;
    for (int l = 0; l < n_lmi; l++) {
        int n = 0;
        if (lmi_evaluate(p, l, NULL, &n, err) < 0)
            return -1;
        double *f = malloc(sizeof(double) * (size_t)(n * n)), *w = malloc(sizeof(double) * (size_t)n);
        if (!f || !w) {
            free(f);
            free(w);
            return ives_err_set(err, "synth: out of memory");
        }
        int rc = lmi_evaluate(p, l, f, &n, err);
        lapack_int info = rc < 0 ? 0 : LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'N', 'U', n, f, n, w);
        if (rc == 0 && info == 0)
            *worst = fmax(*worst, w[n - 1]);
        free(f);
        free(w);
        if (rc < 0)
            return -1;
        if (info != 0)
            return ives_err_set(err, "synth: LAPACKE_dsyev failed (%d)", (int)info);
    }
    return 0;
}

/* gamma I_n as a sum of e_i gamma e_i^T terms */
static int synth_scalar_identity(struct lmi_problem *p, int lmi, int b, int n, int var, double scale,
                                 struct ives_err *err)
{
    for (int i = 0; i < n; i++) {
        double e[SYNTH_NZ2 > SYNTH_NW ? SYNTH_NZ2 : SYNTH_NW] = {0};
        e[i] = 1.0;
        struct lmi_operand op = {.l = {e, n, 1}, .var = var, .r = {e, 1, n}, .scale = scale};
        if (lmi_term(p, lmi, b, b, &op, err) < 0)
            return -1;
    }
    return 0;
}

/*
 * Eq. 32 / eq. 34: [-X, (C2 X + D2 W)^T; *, -I/rho] < 0 on the true X = P^-1.
 * The gamma-scaled bounded-real forms used here solve for gamma X (and
 * gamma W), so the same constraint reads [-X, (C2 X + D2 W)^T; *, -(gamma/rho) I].
 */
static int synth_constraint_z2(struct lmi_problem *p, const struct synth_scaled *sc, const struct synth_vars *v,
                               int var_gamma, double rho, double margin, struct ives_err *err)
{
    int sizes[2] = {NC, SYNTH_NZ2};
    int l = lmi_new(p, 2, sizes, margin, err);
    if (l < 0)
        return -1;
    double c2t[NC * SYNTH_NZ2];
    for (int i = 0; i < SYNTH_NZ2; i++)
        for (int j = 0; j < NC; j++)
            c2t[j * SYNTH_NZ2 + i] = sc->c2[i * NC + j];
    if (synth_term_x(p, l, 0, 0, &(struct lmi_operand){.scale = -1.0}, v, sc, err) < 0 ||
        synth_term_x(p, l, 0, 1, &(struct lmi_operand){.r = {c2t, NC, SYNTH_NZ2}, .scale = 1.0},
                     v, sc, err) < 0 ||
        synth_term_w(p, l, 0, 1,
                     &(struct lmi_operand){.transpose = true, .r = {sc->d2, 1, SYNTH_NZ2}, .scale = 1.0},
                     v, sc, err) < 0 ||
        synth_scalar_identity(p, l, 1, SYNTH_NZ2, var_gamma, -1.0 / rho, err) < 0)
        return -1;
    return 0;
}

static int synth_positive_x(struct lmi_problem *p, const struct synth_scaled *sc, const struct synth_vars *v,
                            double margin, struct ives_err *err)
{
    int sizes[1] = {NC};
    int l = lmi_new(p, 1, sizes, margin, err);
    if (l < 0)
        return -1;
    return synth_term_x(p, l, 0, 0, &(struct lmi_operand){.scale = -1.0}, v, sc, err);
}

static int synth_positive(struct lmi_problem *p, int var, int n, double margin, struct ives_err *err)
{
    int sizes[1] = {n};
    int l = lmi_new(p, 1, sizes, margin, err);
    if (l < 0)
        return -1;
    return lmi_term(p, l, 0, 0, &(struct lmi_operand){.var = var, .scale = -1.0}, err);
}

/* Solves, checks the first n_lmi LMIs independently, and returns either the
 * structured gain or, for the unstructured first step, alpha. */
static int synth_finish(struct lmi_problem *p, int n_lmi, int vg, const struct synth_vars *v,
                        const struct synth_scaled *sc, struct synth_gains *g, double *alpha_out,
                        struct ives_err *err)
{
    if (lmi_solve(p, &g->solver, err) < 0)
        return -1;
    g->gamma = lmi_value(p, vg)[0];
    if (synth_worst_eig(p, n_lmi, &g->lmi_max_eig, err) < 0)
        return -1;
    return sc->structured ? synth_gain(p, v, sc, g->k, err) : synth_alpha(p, v, sc, alpha_out, err);
}

/* Strictness margin of every LMI, in the balanced coordinates. */
#define SYNTH_MARGIN 1e-7

/* One step of the two-step design: alpha == NULL solves with X and W full and
 * returns alpha_out; otherwise the structured problem in the alpha coordinates. */
static int synth_delay_free_step(const struct synth_design *d, const double *alpha, double rho,
                                 struct synth_gains *g, double *alpha_out, struct ives_err *err)
{
    struct synth_scaled sc;
    if (synth_balance(d, alpha, &sc, err) < 0)
        return -1;
    memset(g, 0, sizeof *g);
    g->eta = NAN;
    g->rho = rho;
    struct lmi_problem *p = NULL;
    if (lmi_problem_create(&p, err) < 0)
        return -1;
    int rc = -1;
    struct synth_vars v;
    int vg;
    if (synth_make_vars(p, &sc, &v, err) < 0 || (vg = lmi_var_sym(p, 1, "gamma", err)) < 0 ||
        lmi_objective(p, vg, NULL, 1.0, err) < 0)
        goto out_free_problem;
    {
        /* Eq. 33: [sym(A X + B_u W), B_w, (C1 X + D1 W)^T; *, -gamma I, 0; *, *, -gamma I] < 0 */
        int sizes[3] = {NC, SYNTH_NW, SYNTH_NZ1};
        int l = lmi_new(p, 3, sizes, SYNTH_MARGIN, err);
        double c1t[NC * SYNTH_NZ1];
        for (int i = 0; i < SYNTH_NZ1; i++)
            for (int j = 0; j < NC; j++)
                c1t[j * SYNTH_NZ1 + i] = sc.c1[i * NC + j];
        if (l < 0 ||
            synth_term_x(p, l, 0, 0, &(struct lmi_operand){.l = {sc.a, NC, NC}, .scale = 1.0, .symmetrise = true},
                         &v, &sc, err) < 0 ||
            synth_term_w(p, l, 0, 0, &(struct lmi_operand){.l = {sc.bu, NC, 1}, .scale = 1.0, .symmetrise = true},
                         &v, &sc, err) < 0 ||
            lmi_const(p, l, 0, 1, sc.bw, 1.0, err) < 0 ||
            synth_term_x(p, l, 0, 2, &(struct lmi_operand){.r = {c1t, NC, SYNTH_NZ1}, .scale = 1.0},
                         &v, &sc, err) < 0 ||
            synth_term_w(p, l, 0, 2,
                         &(struct lmi_operand){.transpose = true, .r = {sc.d1, 1, SYNTH_NZ1}, .scale = 1.0},
                         &v, &sc, err) < 0 ||
            synth_scalar_identity(p, l, 1, SYNTH_NW, vg, -1.0, err) < 0 ||
            synth_scalar_identity(p, l, 2, SYNTH_NZ1, vg, -1.0, err) < 0)
            goto out_free_problem;
    }
    if (synth_positive_x(p, &sc, &v, SYNTH_MARGIN, err) < 0 ||
        synth_constraint_z2(p, &sc, &v, vg, rho, SYNTH_MARGIN, err) < 0)
        goto out_free_problem;
    rc = synth_finish(p, 3, vg, &v, &sc, g, alpha_out, err);

out_free_problem:
    lmi_problem_free(p);
    return rc;
}

static int synth_delay_dependent_step(const struct synth_design *d, const double *alpha, double tau_max_s,
                                      double eta, double rho, struct synth_gains *g, double *alpha_out,
                                      struct ives_err *err)
{
    if (!(tau_max_s > 0.0) || !(eta > 0.0) || !(rho > 0.0))
        return ives_err_set(err, "synth: tau_max, eta and rho must be positive (%g, %g, %g)",
                            tau_max_s, eta, rho);
    struct synth_scaled sc;
    if (synth_balance(d, alpha, &sc, err) < 0)
        return -1;
    memset(g, 0, sizeof *g);
    g->eta = eta;
    g->rho = rho;
    g->tau_max_s = tau_max_s;
    struct lmi_problem *p = NULL;
    if (lmi_problem_create(&p, err) < 0)
        return -1;
    int rc = -1;
    const double st = sqrt(tau_max_s);
    struct synth_vars v;
    int vq, vr, vg;
    if (synth_make_vars(p, &sc, &v, err) < 0 || (vq = lmi_var_sym(p, NC, "Q~", err)) < 0 ||
        (vr = lmi_var_sym(p, NC, "R~", err)) < 0 || (vg = lmi_var_sym(p, 1, "gamma", err)) < 0 ||
        lmi_objective(p, vg, NULL, 1.0, err) < 0)
        goto out_free_problem;
    {
        /* rows: x, x(t - tau), w, the tau x'^T Q x' term, z1, the cross-term bound */
        int sizes[6] = {NC, NC, SYNTH_NW, NC, SYNTH_NZ1, NC};
        int l = lmi_new(p, 6, sizes, SYNTH_MARGIN, err);
        double c1t[NC * SYNTH_NZ1], but[NC], bwt[SYNTH_NW * NC];
        for (int i = 0; i < SYNTH_NZ1; i++)
            for (int j = 0; j < NC; j++)
                c1t[j * SYNTH_NZ1 + i] = sc.c1[i * NC + j];
        for (int i = 0; i < NC; i++) {
            but[i] = sc.bu[i];
            for (int j = 0; j < SYNTH_NW; j++)
                bwt[j * NC + i] = sc.bw[i * SYNTH_NW + j];
        }
        if (l < 0 ||
            /* (1,1) sym(A X + B_u W) + R~ */
            synth_term_x(p, l, 0, 0, &(struct lmi_operand){.l = {sc.a, NC, NC}, .scale = 1.0, .symmetrise = true},
                         &v, &sc, err) < 0 ||
            synth_term_w(p, l, 0, 0, &(struct lmi_operand){.l = {sc.bu, NC, 1}, .scale = 1.0, .symmetrise = true},
                         &v, &sc, err) < 0 ||
            lmi_term(p, l, 0, 0, &(struct lmi_operand){.var = vr, .scale = 1.0}, err) < 0 ||
            /* (1,3) B_w; (1,4) sqrt(tau) X A^T; (1,5) X C1^T; (1,6) sqrt(tau) B_u W */
            lmi_const(p, l, 0, 2, sc.bw, 1.0, err) < 0 ||
            synth_term_x(p, l, 0, 3, &(struct lmi_operand){.r = {sc.at, NC, NC}, .scale = st},
                         &v, &sc, err) < 0 ||
            synth_term_x(p, l, 0, 4, &(struct lmi_operand){.r = {c1t, NC, SYNTH_NZ1}, .scale = 1.0},
                         &v, &sc, err) < 0 ||
            synth_term_w(p, l, 0, 5, &(struct lmi_operand){.l = {sc.bu, NC, 1}, .scale = st},
                         &v, &sc, err) < 0 ||
            /* (2,2) -R~; (2,4) sqrt(tau) W^T B_u^T; (2,5) W^T D1^T */
            lmi_term(p, l, 1, 1, &(struct lmi_operand){.var = vr, .scale = -1.0}, err) < 0 ||
            synth_term_w(p, l, 1, 3, &(struct lmi_operand){.transpose = true, .r = {but, 1, NC}, .scale = st},
                         &v, &sc, err) < 0 ||
            synth_term_w(p, l, 1, 4,
                         &(struct lmi_operand){.transpose = true, .r = {sc.d1, 1, SYNTH_NZ1}, .scale = 1.0},
                         &v, &sc, err) < 0 ||
            /* (3,3) -gamma I; (3,4) sqrt(tau) B_w^T */
            synth_scalar_identity(p, l, 2, SYNTH_NW, vg, -1.0, err) < 0 ||
            lmi_const(p, l, 2, 3, bwt, st, err) < 0 ||
            /* (4,4) -2 eta X + eta^2 Q~ */
            synth_term_x(p, l, 3, 3, &(struct lmi_operand){.scale = -2.0 * eta}, &v, &sc, err) < 0 ||
            lmi_term(p, l, 3, 3, &(struct lmi_operand){.var = vq, .scale = eta * eta}, err) < 0 ||
            /* (5,5) -gamma I (the -gamma^2 / -I pair rescaled, see docs/controller.md); (6,6) -Q~ */
            synth_scalar_identity(p, l, 4, SYNTH_NZ1, vg, -1.0, err) < 0 ||
            lmi_term(p, l, 5, 5, &(struct lmi_operand){.var = vq, .scale = -1.0}, err) < 0)
            goto out_free_problem;
    }
    if (synth_positive_x(p, &sc, &v, SYNTH_MARGIN, err) < 0 || synth_positive(p, vq, NC, SYNTH_MARGIN, err) < 0 ||
        synth_positive(p, vr, NC, SYNTH_MARGIN, err) < 0 ||
        synth_constraint_z2(p, &sc, &v, vg, rho, SYNTH_MARGIN, err) < 0)
        goto out_free_problem;
    rc = synth_finish(p, 5, vg, &v, &sc, g, alpha_out, err);

out_free_problem:
    lmi_problem_free(p);
    return rc;
}

/*
 * The two-step design: the problem with X and W full gives the coupling alpha
 * between the eq. 22 state and the contact deflection; the problem with
 * X^ = blkdiag(X11, x22), W^ = [W1, 0] in the coordinates of alpha then gives
 * K = [W1 X11^-1, 0]: a gain on the eq. 22 state alone, with every LMI of the
 * second step satisfied (docs/controller.md).
 */
/* Eqs. 33-34. */
static int synth_delay_free(const struct synth_design *d, double rho, struct synth_gains *g,
                            struct ives_err *err)
{
    double alpha[N];
    struct synth_gains first;
    if (synth_delay_free_step(d, NULL, rho, &first, alpha, err) < 0)
        return -1;
    return synth_delay_free_step(d, alpha, rho, g, NULL, err);
}

/* Eqs. 31-32 for a fixed eta, rho and tau_max. */
static int synth_delay_dependent(const struct synth_design *d, double tau_max_s, double eta,
                                 double rho, struct synth_gains *g, struct ives_err *err)
{
    double alpha[N];
    struct synth_gains first;
    if (synth_delay_dependent_step(d, NULL, tau_max_s, eta, rho, &first, alpha, err) < 0)
        return -1;
    return synth_delay_dependent_step(d, alpha, tau_max_s, eta, rho, g, NULL, err);
}

int synth_feasible(const struct synth_gains *g)
{
    return (g->solver.status == 0 || g->solver.status == 3) && g->lmi_max_eig < 0.0;
}

static double synth_log_point(double lo, double hi, int i, int n)
{
    return n > 1 ? lo * pow(hi / lo, (double)i / (n - 1)) : lo;
}

int synth_search_delay_free(const struct synth_design *d, const struct ives_synth_params *p,
                            struct synth_gains *best, synth_trial_fn trial, void *user, struct ives_err *err)
{
    int found = 0;
    for (int i = 0; i < p->rho_points; i++) {
        struct synth_gains g;
        double rho = synth_log_point(p->rho_min, p->rho_max, i, p->rho_points);
        if (synth_delay_free(d, rho, &g, err) < 0)
            return -1;
        if (trial)
            trial(user, &g);
        if (synth_feasible(&g) && (!found || g.gamma < best->gamma)) {
            *best = g;
            found = 1;
        }
    }
    return found;
}

int synth_search_delay_dependent(const struct synth_design *d, const struct ives_synth_params *p,
                                 double tau_max_s, struct synth_gains *best, synth_trial_fn trial,
                                 void *user, struct ives_err *err)
{
    int found = 0;
    for (int i = 0; i < p->rho_points; i++) {
        double rho = synth_log_point(p->rho_min, p->rho_max, i, p->rho_points);
        for (int j = 0; j < p->eta_points; j++) {
            struct synth_gains g;
            double eta = synth_log_point(p->eta_min, p->eta_max, j, p->eta_points);
            if (synth_delay_dependent(d, tau_max_s, eta, rho, &g, err) < 0)
                return -1;
            if (trial)
                trial(user, &g);
            if (synth_feasible(&g) && (!found || g.gamma < best->gamma)) {
                *best = g;
                found = 1;
            }
        }
    }
    return found;
}
