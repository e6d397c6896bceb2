/*
 * lmi_sdp: linear matrix inequalities F(vars) <= -margin I in symmetric and
 * full matrix variables, solved as the dual of a CSDP semidefinite program
 * (CSDP 6.2, libsdp). No units of its own: the matrices carry whatever units
 * the caller's model uses (e.g. the bounded-real lemma of the H-infinity
 * synthesis). The mapping to CSDP's form
 *   (P) max tr(C X)  s.t. tr(A_k X) = a_k, X >= 0
 *   (D) min a^T y    s.t. Z = sum_k y_k A_k - C >= 0
 * is: y = every scalar entry of every variable that appears in some LMI
 * (symmetric n x n: the upper triangle row by row, full: row-major),
 * a = the objective coefficients, one CSDP block per LMI with
 *   C = F0 + margin I,   A_k = -dF/dy_k,
 * so that Z = -F(y) - margin I and CSDP's dual objective a^T y is exactly
 * the minimised objective. See docs/controller.md.
 */
#include "lmi_sdp.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <csdp/declarations.h>
#include <lapacke.h>

#include "ives_array.h"

#define LMI_NAME_LEN 32
/* Largest matrix dimension accepted: keeps every n*n product far from INT_MAX
 * (CSDP indexes with int). */
#define LMI_DIM_MAX 4096
/* Relative asymmetry tolerated where a symmetric matrix is required. */
#define LMI_SYM_TOL 1e-10

struct lmi_var {
    char name[LMI_NAME_LEN];
    int rows, cols;
    bool sym;
    int nscalar;   /* n(n+1)/2 for symmetric, rows*cols for full */
    int first;     /* index of the first scalar entry in the global y */
    double *value; /* rows x cols, row-major */
    double *objc;  /* objective coefficient of each scalar entry */
};

/* scale * L * op(V) * R placed at block (bi, bj). */
struct lmi_term {
    int bi, bj;
    int var;
    bool transpose, symmetrise;
    double scale;
    double *l; /* size[bi] x (op(V) rows), row-major; NULL = identity */
    double *r; /* (op(V) cols) x size[bj], row-major; NULL = identity */
};

struct lmi_lmi {
    int nblocks;
    int *size;   /* block sizes */
    int *offset; /* first row of each block */
    int n;       /* total size */
    double margin;
    double *f0;  /* n x n constant part, kept exactly symmetric */
    struct lmi_term *terms;
    int nterms;
    size_t cap_terms;
};

struct lmi_problem {
    struct lmi_var *vars;
    int nvars;
    size_t cap_vars;
    struct lmi_lmi *lmis;
    int nlmis;
    size_t cap_lmis;
    int nscalar; /* total scalar entries of all variables */
};

/* One entry of one CSDP constraint matrix before assembly: y index, LMI
 * (CSDP block - 1), 1-based upper-triangle position, value of dF/dy. */
struct lmi_trip {
    int y, blk, i, j;
    double v;
};

struct lmi_trips {
    struct lmi_trip *t;
    size_t n, cap;
};

/* ------------------------------------------------------------ helpers */


static int lmi_check_var(const struct lmi_problem *p, int var, const char *what,
                         struct ives_err *err)
{
    if (var < 0 || var >= p->nvars)
        return ives_err_set(err, "lmi: %s: variable id %d does not exist (%d variables defined)",
                            what, var, p->nvars);
    return 0;
}

static int lmi_check_lmi(const struct lmi_problem *p, int lmi, const char *what,
                         struct ives_err *err)
{
    if (lmi < 0 || lmi >= p->nlmis)
        return ives_err_set(err, "lmi: %s: LMI id %d does not exist (%d LMIs defined)", what, lmi,
                            p->nlmis);
    return 0;
}

static int lmi_check_block(const struct lmi_lmi *m, int lmi, int bi, int bj, const char *what,
                           struct ives_err *err)
{
    if (bi < 0 || bi >= m->nblocks || bj < 0 || bj >= m->nblocks)
        return ives_err_set(err, "lmi: %s: block (%d, %d) outside LMI %d, which has %d blocks",
                            what, bi, bj, lmi, m->nblocks);
    return 0;
}

/* Index of the first non-finite entry, or -1. */
static long lmi_first_nonfinite(const double *x, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!ives_finite(x[i]))
            return (long)i;
    return -1;
}

static double lmi_max_abs(const double *x, size_t n)
{
    double m = 0.0;
    for (size_t i = 0; i < n; i++)
        if (fabs(x[i]) > m)
            m = fabs(x[i]);
    return m;
}

/* Largest |A_ij - A_ji| of an n x n row-major matrix, relative to max |A|. */
static double lmi_asymmetry(const double *a, int n)
{
    double amax = lmi_max_abs(a, (size_t)n * (size_t)n);
    double d = 0.0;
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            double e = fabs(a[i * n + j] - a[j * n + i]);
            if (e > d)
                d = e;
        }
    return amax > 0.0 ? d / amax : 0.0;
}

/* Position of entry (i, j), i <= j, of a symmetric n x n variable in its
 * scalar list (upper triangle row by row). */
static int lmi_sym_index(int n, int i, int j)
{
    return i * n - i * (i - 1) / 2 + (j - i);
}

/* ---------------------------------------------------------- problem */

int lmi_problem_create(struct lmi_problem **out, struct ives_err *err)
{
    if (!out)
        return ives_err_set(err, "lmi: problem_create: output pointer is NULL");
    *out = calloc(1, sizeof **out);
    if (!*out)
        return ives_err_set(err, "lmi: problem_create: out of memory");
    return 0;
}

void lmi_problem_free(struct lmi_problem *p)
{
    if (!p)
        return;
    for (int v = 0; v < p->nvars; v++) {
        free(p->vars[v].value);
        free(p->vars[v].objc);
    }
    free(p->vars);
    for (int m = 0; m < p->nlmis; m++) {
        struct lmi_lmi *L = &p->lmis[m];
        for (int t = 0; t < L->nterms; t++) {
            free(L->terms[t].l);
            free(L->terms[t].r);
        }
        free(L->terms);
        free(L->size);
        free(L->offset);
        free(L->f0);
    }
    free(p->lmis);
    free(p);
}

/* -------------------------------------------------------- variables */

static int lmi_var_add(struct lmi_problem *p, int rows, int cols, bool sym, const char *name,
                       struct ives_err *err)
{
    const char *kind = sym ? "var_sym" : "var_full";
    if (!p)
        return ives_err_set(err, "lmi: %s: problem is NULL", kind);
    if (rows < 1 || cols < 1 || rows > LMI_DIM_MAX || cols > LMI_DIM_MAX)
        return ives_err_set(err, "lmi: %s '%s': size %d x %d outside 1..%d", kind,
                            name ? name : "?", rows, cols, LMI_DIM_MAX);
    int nscalar = sym ? rows * (rows + 1) / 2 : rows * cols;
    if (nscalar > INT_MAX - p->nscalar)
        return ives_err_set(err, "lmi: %s '%s': too many scalar variables", kind,
                            name ? name : "?");
    struct lmi_var *vars = ives_array_reserve(p->vars, &p->cap_vars, (size_t)p->nvars + 1, sizeof *vars, 8);
    if (!vars)
        return ives_err_set(err, "lmi: %s: out of memory", kind);
    p->vars = vars;
    struct lmi_var *v = &p->vars[p->nvars];
    memset(v, 0, sizeof *v);
    if (name && name[0])
        snprintf(v->name, sizeof v->name, "%s", name);
    else
        snprintf(v->name, sizeof v->name, "var%d", p->nvars);
    v->rows = rows;
    v->cols = cols;
    v->sym = sym;
    v->nscalar = nscalar;
    v->first = p->nscalar;
    v->value = calloc((size_t)rows * (size_t)cols, sizeof *v->value);
    v->objc = calloc((size_t)nscalar, sizeof *v->objc);
    if (!v->value || !v->objc) {
        free(v->value);
        free(v->objc);
        return ives_err_set(err, "lmi: %s '%s': out of memory", kind, v->name);
    }
    p->nscalar += nscalar;
    return p->nvars++;
}

int lmi_var_sym(struct lmi_problem *p, int n, const char *name, struct ives_err *err)
{
    return lmi_var_add(p, n, n, true, name, err);
}

int lmi_var_full(struct lmi_problem *p, int rows, int cols, const char *name,
                 struct ives_err *err)
{
    return lmi_var_add(p, rows, cols, false, name, err);
}

int lmi_objective(struct lmi_problem *p, int var, const double *c, double coef,
                  struct ives_err *err)
{
    if (!p)
        return ives_err_set(err, "lmi: objective: problem is NULL");
    if (lmi_check_var(p, var, "objective", err))
        return -1;
    struct lmi_var *v = &p->vars[var];
    if (!ives_finite(coef))
        return ives_err_set(err, "lmi: objective on '%s': coefficient is %g", v->name, coef);
    if (!c && v->rows != v->cols)
        return ives_err_set(err,
                            "lmi: objective on '%s': C == NULL means trace, but '%s' is %d x %d",
                            v->name, v->name, v->rows, v->cols);
    if (c) {
        long bad = lmi_first_nonfinite(c, (size_t)v->rows * (size_t)v->cols);
        if (bad >= 0)
            return ives_err_set(err, "lmi: objective on '%s': C[%ld][%ld] is %g", v->name,
                                bad / v->cols, bad % v->cols, c[bad]);
    }
    /* trace(C^T V) = sum_ij C_ij V_ij; a symmetric V_ij = V_ji is one y. */
    for (int i = 0; i < v->rows; i++)
        for (int j = 0; j < v->cols; j++) {
            double cij = c ? c[i * v->cols + j] : (i == j ? 1.0 : 0.0);
            if (cij == 0.0)
                continue;
            int s;
            if (v->sym)
                s = i <= j ? lmi_sym_index(v->rows, i, j) : lmi_sym_index(v->rows, j, i);
            else
                s = i * v->cols + j;
            v->objc[s] += coef * cij;
        }
    return 0;
}

/* ------------------------------------------------------------- LMIs */

int lmi_new(struct lmi_problem *p, int nblocks, const int *block_sizes, double margin,
            struct ives_err *err)
{
    if (!p)
        return ives_err_set(err, "lmi: new: problem is NULL");
    if (nblocks < 1 || !block_sizes)
        return ives_err_set(err, "lmi: new: need at least one block (nblocks = %d%s)", nblocks,
                            block_sizes ? "" : ", block_sizes NULL");
    if (!ives_finite(margin) || margin < 0.0)
        return ives_err_set(err, "lmi: new: margin %g must be finite and >= 0", margin);
    int n = 0;
    for (int b = 0; b < nblocks; b++) {
        if (block_sizes[b] < 1 || block_sizes[b] > LMI_DIM_MAX - n)
            return ives_err_set(err, "lmi: new: block %d size %d (total must stay in 1..%d)", b,
                                block_sizes[b], LMI_DIM_MAX);
        n += block_sizes[b];
    }
    struct lmi_lmi *lmis = ives_array_reserve(p->lmis, &p->cap_lmis, (size_t)p->nlmis + 1, sizeof *lmis, 8);
    if (!lmis)
        return ives_err_set(err, "lmi: new: out of memory");
    p->lmis = lmis;
    struct lmi_lmi *m = &p->lmis[p->nlmis];
    memset(m, 0, sizeof *m);
    m->size = malloc((size_t)nblocks * sizeof *m->size);
    m->offset = malloc((size_t)nblocks * sizeof *m->offset);
    m->f0 = calloc((size_t)n * (size_t)n, sizeof *m->f0);
    if (!m->size || !m->offset || !m->f0) {
        free(m->size);
        free(m->offset);
        free(m->f0);
        return ives_err_set(err, "lmi: new: out of memory for an LMI of size %d", n);
    }
    m->nblocks = nblocks;
    m->n = n;
    m->margin = margin;
    for (int b = 0, off = 0; b < nblocks; b++) {
        m->size[b] = block_sizes[b];
        m->offset[b] = off;
        off += block_sizes[b];
    }
    return p->nlmis++;
}

/* op(V) dimensions of a term on variable v. */
static void lmi_op_dims(const struct lmi_var *v, bool transpose, int *p_rows, int *p_cols)
{
    *p_rows = transpose ? v->cols : v->rows;
    *p_cols = transpose ? v->rows : v->cols;
}

/* The (a, b) entries of op(V) that scalar entry s of v sets to 1: one for a
 * full variable, (i, j) and (j, i) for an off-diagonal symmetric entry. */
static int lmi_scalar_pairs(const struct lmi_var *v, int s, bool transpose, int pairs[2][2])
{
    if (!v->sym) {
        int i = s / v->cols, j = s % v->cols;
        pairs[0][0] = transpose ? j : i;
        pairs[0][1] = transpose ? i : j;
        return 1;
    }
    int n = v->rows, i = 0;
    while (s >= n - i) { /* walk the rows of the upper triangle */
        s -= n - i;
        i++;
    }
    int j = i + s;
    pairs[0][0] = i;
    pairs[0][1] = j;
    if (i == j)
        return 1;
    pairs[1][0] = j;
    pairs[1][1] = i;
    return 2;
}

/* Dense M = L * E_ab * R (E_ab the unit matrix at (a, b) of op(V)), added
 * into m (br x bc). */
static void lmi_add_outer(const struct lmi_term *t, int br, int bc, int pr, int a, int b,
                          double *m)
{
    for (int r = 0; r < br; r++) {
        double lra = t->l ? t->l[r * pr + a] : (r == a ? 1.0 : 0.0);
        if (lra == 0.0)
            continue;
        for (int c = 0; c < bc; c++) {
            double rbc = t->r ? t->r[b * bc + c] : (b == c ? 1.0 : 0.0);
            m[r * bc + c] += lra * rbc;
        }
    }
}

int lmi_term(struct lmi_problem *p, int lmi, int bi, int bj, const struct lmi_operand *op,
             struct ives_err *err)
{
    if (!p)
        return ives_err_set(err, "lmi: term: problem is NULL");
    if (!op)
        return ives_err_set(err, "lmi: term: operand is NULL");
    if (lmi_check_lmi(p, lmi, "term", err) || lmi_check_var(p, op->var, "term", err))
        return -1;
    struct lmi_lmi *m = &p->lmis[lmi];
    if (lmi_check_block(m, lmi, bi, bj, "term", err))
        return -1;
    const struct lmi_var *v = &p->vars[op->var];
    const struct lmi_factor *l = &op->l, *r = &op->r;
    int br = m->size[bi], bc = m->size[bj], pr, pc;
    lmi_op_dims(v, op->transpose, &pr, &pc);
    const char *vt = op->transpose ? "^T" : "";
    if (!ives_finite(op->scale))
        return ives_err_set(err, "lmi: term on '%s' in LMI %d block (%d,%d): scale is %g",
                            v->name, lmi, bi, bj, op->scale);
    if (l->m) {
        if (l->rows != br || l->cols != pr)
            return ives_err_set(err,
                                "lmi: term on '%s%s' in LMI %d block (%d,%d): L is %d x %d, "
                                "needs %d x %d (block rows x op(V) rows)",
                                v->name, vt, lmi, bi, bj, l->rows, l->cols, br, pr);
        long bad = lmi_first_nonfinite(l->m, (size_t)br * (size_t)pr);
        if (bad >= 0)
            return ives_err_set(err, "lmi: term on '%s' in LMI %d block (%d,%d): L[%ld][%ld] is %g",
                                v->name, lmi, bi, bj, bad / pr, bad % pr, l->m[bad]);
    } else if (br != pr || !((l->rows == 0 && l->cols == 0) || (l->rows == br && l->cols == pr))) {
        return ives_err_set(err,
                            "lmi: term on '%s%s' in LMI %d block (%d,%d): L = identity needs "
                            "block rows %d == op(V) rows %d (L size given %d x %d)",
                            v->name, vt, lmi, bi, bj, br, pr, l->rows, l->cols);
    }
    if (r->m) {
        if (r->rows != pc || r->cols != bc)
            return ives_err_set(err,
                                "lmi: term on '%s%s' in LMI %d block (%d,%d): R is %d x %d, "
                                "needs %d x %d (op(V) cols x block cols)",
                                v->name, vt, lmi, bi, bj, r->rows, r->cols, pc, bc);
        long bad = lmi_first_nonfinite(r->m, (size_t)pc * (size_t)bc);
        if (bad >= 0)
            return ives_err_set(err, "lmi: term on '%s' in LMI %d block (%d,%d): R[%ld][%ld] is %g",
                                v->name, lmi, bi, bj, bad / bc, bad % bc, r->m[bad]);
    } else if (pc != bc || !((r->rows == 0 && r->cols == 0) || (r->rows == pc && r->cols == bc))) {
        return ives_err_set(err,
                            "lmi: term on '%s%s' in LMI %d block (%d,%d): R = identity needs "
                            "op(V) cols %d == block cols %d (R size given %d x %d)",
                            v->name, vt, lmi, bi, bj, pc, bc, r->rows, r->cols);
    }

    struct lmi_term t = {.bi = bi, .bj = bj, .var = op->var, .transpose = op->transpose,
                         .symmetrise = op->symmetrise && bi == bj, .scale = op->scale};
    if (l->m) {
        t.l = malloc((size_t)br * (size_t)pr * sizeof *t.l);
        if (!t.l)
            return ives_err_set(err, "lmi: term: out of memory");
        memcpy(t.l, l->m, (size_t)br * (size_t)pr * sizeof *t.l);
    }
    if (r->m) {
        t.r = malloc((size_t)pc * (size_t)bc * sizeof *t.r);
        if (!t.r)
            goto out_free_l;
        memcpy(t.r, r->m, (size_t)pc * (size_t)bc * sizeof *t.r);
    }

    /* A diagonal-block term used as is must be symmetric for every value of
     * V, i.e. L E_ab R (+ L E_ba R) symmetric for every scalar entry; only
     * its upper triangle reaches CSDP, so an asymmetric one would silently
     * be a different LMI. */
    if (bi == bj && !t.symmetrise) {
        double *mm = malloc((size_t)br * (size_t)br * sizeof *mm);
        if (!mm)
            goto out_free_r;
        for (int s = 0; s < v->nscalar; s++) {
            int pairs[2][2];
            int np = lmi_scalar_pairs(v, s, op->transpose, pairs);
            memset(mm, 0, (size_t)br * (size_t)br * sizeof *mm);
            for (int q = 0; q < np; q++)
                lmi_add_outer(&t, br, br, pr, pairs[q][0], pairs[q][1], mm);
            if (lmi_asymmetry(mm, br) > LMI_SYM_TOL) {
                free(mm);
                free(t.r);
                free(t.l);
                return ives_err_set(err,
                                    "lmi: term on '%s%s' in LMI %d diagonal block %d is not "
                                    "symmetric for every value of '%s' (pass symmetrise = true "
                                    "for L V R + (L V R)^T)",
                                    v->name, vt, lmi, bi, v->name);
            }
        }
        free(mm);
    }

    struct lmi_term *terms = ives_array_reserve(m->terms, &m->cap_terms, (size_t)m->nterms + 1, sizeof *terms, 8);
    if (!terms)
        goto out_free_r;
    m->terms = terms;
    m->terms[m->nterms++] = t;
    return 0;

out_free_r:
    free(t.r);
out_free_l:
    free(t.l);
    return ives_err_set(err, "lmi: term: out of memory");
}

int lmi_term_eye(struct lmi_problem *p, int lmi, int bi, int var, double scale,
                 struct ives_err *err)
{
    if (!p)
        return ives_err_set(err, "lmi: term_eye: problem is NULL");
    if (lmi_check_lmi(p, lmi, "term_eye", err) || lmi_check_var(p, var, "term_eye", err))
        return -1;
    const struct lmi_lmi *m = &p->lmis[lmi];
    if (lmi_check_block(m, lmi, bi, bi, "term_eye", err))
        return -1;
    const struct lmi_var *v = &p->vars[var];
    if (v->rows != 1 || v->cols != 1)
        return ives_err_set(err, "lmi: term_eye: '%s' is %d x %d, needs 1 x 1", v->name,
                            v->rows, v->cols);
    int n = m->size[bi];
    double *e = calloc((size_t)n, sizeof *e);
    if (!e)
        return ives_err_set(err, "lmi: term_eye: out of memory");
    /* scale v I = sum_i e_i v e_i^T */
    for (int i = 0; i < n; i++) {
        e[i] = 1.0;
        struct lmi_operand op = {.l = {e, n, 1}, .var = var, .r = {e, 1, n}, .scale = scale};
        if (lmi_term(p, lmi, bi, bi, &op, err)) {
            free(e);
            return -1;
        }
        e[i] = 0.0;
    }
    free(e);
    return 0;
}

int lmi_const(struct lmi_problem *p, int lmi, int bi, int bj, const double *c, double scale,
              struct ives_err *err)
{
    if (!p)
        return ives_err_set(err, "lmi: const: problem is NULL");
    if (lmi_check_lmi(p, lmi, "const", err))
        return -1;
    struct lmi_lmi *m = &p->lmis[lmi];
    if (lmi_check_block(m, lmi, bi, bj, "const", err))
        return -1;
    if (!c)
        return ives_err_set(err, "lmi: const in LMI %d block (%d,%d): matrix is NULL", lmi, bi, bj);
    if (!ives_finite(scale))
        return ives_err_set(err, "lmi: const in LMI %d block (%d,%d): scale is %g", lmi, bi, bj,
                            scale);
    int br = m->size[bi], bc = m->size[bj];
    long bad = lmi_first_nonfinite(c, (size_t)br * (size_t)bc);
    if (bad >= 0)
        return ives_err_set(err, "lmi: const in LMI %d block (%d,%d): C[%ld][%ld] is %g", lmi, bi,
                            bj, bad / bc, bad % bc, c[bad]);
    if (bi == bj && lmi_asymmetry(c, br) > LMI_SYM_TOL)
        return ives_err_set(err,
                            "lmi: const in LMI %d diagonal block %d: C is not symmetric "
                            "(relative asymmetry %.3g)",
                            lmi, bi, lmi_asymmetry(c, br));
    int n = m->n, ro = m->offset[bi], co = m->offset[bj];
    for (int r = 0; r < br; r++)
        for (int k = 0; k < bc; k++) {
            double x;
            if (bi == bj) {
                if (k < r)
                    continue;
                x = scale * 0.5 * (c[r * bc + k] + c[k * bc + r]);
            } else {
                x = scale * c[r * bc + k];
            }
            m->f0[(ro + r) * n + (co + k)] += x;
            if (ro + r != co + k)
                m->f0[(co + k) * n + (ro + r)] += x;
        }
    return 0;
}

/* ------------------------------------------------- values, evaluate */

const double *lmi_value(const struct lmi_problem *p, int var)
{
    if (!p || var < 0 || var >= p->nvars)
        return NULL;
    return p->vars[var].value;
}

int lmi_set_value(struct lmi_problem *p, int var, const double *v, struct ives_err *err)
{
    if (!p)
        return ives_err_set(err, "lmi: set_value: problem is NULL");
    if (lmi_check_var(p, var, "set_value", err))
        return -1;
    struct lmi_var *x = &p->vars[var];
    if (!v)
        return ives_err_set(err, "lmi: set_value '%s': value is NULL", x->name);
    size_t ne = (size_t)x->rows * (size_t)x->cols;
    long bad = lmi_first_nonfinite(v, ne);
    if (bad >= 0)
        return ives_err_set(err, "lmi: set_value '%s': [%ld][%ld] is %g", x->name,
                            bad / x->cols, bad % x->cols, v[bad]);
    if (x->sym && lmi_asymmetry(v, x->rows) > LMI_SYM_TOL)
        return ives_err_set(err, "lmi: set_value '%s': symmetric variable given an asymmetric value",
                            x->name);
    for (int i = 0; i < x->rows; i++)
        for (int j = 0; j < x->cols; j++)
            x->value[i * x->cols + j] =
                x->sym ? 0.5 * (v[i * x->cols + j] + v[j * x->cols + i]) : v[i * x->cols + j];
    return 0;
}

/* f += the term at the variable's current value, through dense products
 * (a code path independent of the sparse CSDP assembly). */
static int lmi_eval_term(const struct lmi_problem *p, const struct lmi_lmi *m,
                         const struct lmi_term *t, double *f)
{
    const struct lmi_var *v = &p->vars[t->var];
    int br = m->size[t->bi], bc = m->size[t->bj], pr, pc, n = m->n;
    lmi_op_dims(v, t->transpose, &pr, &pc);
    double *vr = malloc((size_t)pr * (size_t)bc * sizeof *vr); /* op(V) R */
    double *mm = malloc((size_t)br * (size_t)bc * sizeof *mm); /* L op(V) R */
    if (!vr || !mm) {
        free(vr);
        free(mm);
        return -1;
    }
    for (int a = 0; a < pr; a++)
        for (int c = 0; c < bc; c++) {
            double s = 0.0;
            for (int b = 0; b < pc; b++) {
                double vab = t->transpose ? v->value[b * v->cols + a] : v->value[a * v->cols + b];
                double rbc = t->r ? t->r[b * bc + c] : (b == c ? 1.0 : 0.0);
                s += vab * rbc;
            }
            vr[a * bc + c] = s;
        }
    for (int r = 0; r < br; r++)
        for (int c = 0; c < bc; c++) {
            double s = 0.0;
            if (t->l) {
                for (int a = 0; a < pr; a++)
                    s += t->l[r * pr + a] * vr[a * bc + c];
            } else {
                s = vr[r * bc + c];
            }
            mm[r * bc + c] = t->scale * s;
        }
    int ro = m->offset[t->bi], co = m->offset[t->bj];
    for (int r = 0; r < br; r++)
        for (int c = 0; c < bc; c++) {
            double x = mm[r * bc + c];
            if (t->bi == t->bj) {
                if (c < r)
                    continue; /* upper triangle, mirrored below: what CSDP sees */
                if (t->symmetrise)
                    x += mm[c * bc + r];
            }
            f[(ro + r) * n + (co + c)] += x;
            if (ro + r != co + c)
                f[(co + c) * n + (ro + r)] += x;
        }
    free(vr);
    free(mm);
    return 0;
}

int lmi_evaluate(const struct lmi_problem *p, int lmi, double *f, int *n, struct ives_err *err)
{
    if (!p)
        return ives_err_set(err, "lmi: evaluate: problem is NULL");
    if (lmi_check_lmi(p, lmi, "evaluate", err))
        return -1;
    const struct lmi_lmi *m = &p->lmis[lmi];
    if (n)
        *n = m->n;
    if (!f)
        return 0; /* size query */
    memcpy(f, m->f0, (size_t)m->n * (size_t)m->n * sizeof *f);
    for (int t = 0; t < m->nterms; t++)
        if (lmi_eval_term(p, m, &m->terms[t], f))
            return ives_err_set(err, "lmi: evaluate: out of memory");
    return 0;
}

int lmi_max_eig(const struct lmi_problem *p, int lmi, double *max_eig, double *max_abs_eig,
                struct ives_err *err)
{
    int n = 0;
    if (lmi_evaluate(p, lmi, NULL, &n, err))
        return -1;
    double *f = malloc((size_t)n * (size_t)n * sizeof *f);
    double *w = malloc((size_t)n * sizeof *w);
    int rc = -1;
    if (!f || !w) {
        ives_err_set(err, "lmi: max_eig: out of memory");
        goto out_free_f;
    }
    if (lmi_evaluate(p, lmi, f, &n, err))
        goto out_free_f;
    lapack_int info = LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'N', 'U', n, f, n, w);
    if (info != 0) {
        ives_err_set(err, "lmi: max_eig: LAPACKE_dsyev failed on LMI %d (info %d)", lmi,
                     (int)info);
        goto out_free_f;
    }
    if (max_eig)
        *max_eig = w[n - 1];
    if (max_abs_eig)
        *max_abs_eig = fmax(fabs(w[0]), fabs(w[n - 1]));
    rc = 0;
out_free_f:
    free(f);
    free(w);
    return rc;
}

/* ------------------------------------------------ CSDP assembly */

static int lmi_trip_push(struct lmi_trips *b, int y, int blk, int gi, int gj, double v)
{
    if (v == 0.0)
        return 0;
    struct lmi_trip *t = ives_array_reserve(b->t, &b->cap, b->n + 1, sizeof *t, 1024);
    if (!t)
        return -1;
    b->t = t;
    int lo = gi < gj ? gi : gj, hi = gi < gj ? gj : gi;
    b->t[b->n++] = (struct lmi_trip){.y = y, .blk = blk, .i = lo + 1, .j = hi + 1, .v = v};
    return 0;
}

/* Dense accumulator for dF/dy of one scalar entry in one LMI: the upper
 * triangle, with the list of positions touched so that only those are read
 * back and cleared. */
struct lmi_acc {
    int n;
    double *val;         /* n x n, only i <= j used */
    unsigned char *mark; /* position already in `touched` */
    int *touched;
    int ntouched;
};

static void lmi_acc_add(struct lmi_acc *acc, int gi, int gj, double x)
{
    int lo = gi < gj ? gi : gj, hi = gi < gj ? gj : gi;
    int pos = lo * acc->n + hi;
    if (!acc->mark[pos]) {
        acc->mark[pos] = 1;
        acc->touched[acc->ntouched++] = pos;
    }
    acc->val[pos] += x;
}

/* Adds to acc the upper triangle of d(term)/dy for scalar entry s of the
 * term's variable, with the placement rules of lmi_eval_term: mirrored
 * off-diagonal blocks, M + M^T for a symmetrised diagonal block, the upper
 * triangle of a symmetric M otherwise. */
static void lmi_term_scalar(const struct lmi_problem *p, const struct lmi_lmi *m,
                            const struct lmi_term *t, int s, struct lmi_acc *acc)
{
    const struct lmi_var *v = &p->vars[t->var];
    int br = m->size[t->bi], bc = m->size[t->bj], pr, pc;
    lmi_op_dims(v, t->transpose, &pr, &pc);
    int ro = m->offset[t->bi], co = m->offset[t->bj];
    bool diag = t->bi == t->bj;
    int pairs[2][2];
    int np = lmi_scalar_pairs(v, s, t->transpose, pairs);
    for (int q = 0; q < np; q++) {
        int a = pairs[q][0], b = pairs[q][1];
        int r0 = t->l ? 0 : a, r1 = t->l ? br : a + 1; /* identity: one row */
        int c0 = t->r ? 0 : b, c1 = t->r ? bc : b + 1;
        for (int r = r0; r < r1; r++) {
            double lra = t->l ? t->l[r * pr + a] : 1.0;
            if (lra == 0.0)
                continue;
            for (int c = c0; c < c1; c++) {
                double rbc = t->r ? t->r[b * bc + c] : 1.0;
                if (rbc == 0.0)
                    continue;
                double x = t->scale * lra * rbc;
                int gi = ro + r, gj = co + c;
                if (diag && t->symmetrise)
                    x = gi == gj ? 2.0 * x : x;
                else if (diag && gi > gj)
                    continue;
                lmi_acc_add(acc, gi, gj, x);
            }
        }
    }
}

static int lmi_int_cmp(const void *pa, const void *pb)
{
    int a = *(const int *)pa, b = *(const int *)pb;
    return (a > b) - (a < b);
}

/* Every nonzero entry of every dF/dy_k, summed over the terms, in the order
 * CSDP needs: by y, then LMI (block), then row i, then column j. */
static int lmi_assemble(const struct lmi_problem *p, struct lmi_trips *out)
{
    int nmax = 0;
    for (int blk = 0; blk < p->nlmis; blk++)
        if (p->lmis[blk].n > nmax)
            nmax = p->lmis[blk].n;
    size_t nn = (size_t)nmax * (size_t)nmax;
    struct lmi_acc acc = {.val = calloc(nn, sizeof(double)),
                          .mark = calloc(nn, 1),
                          .touched = malloc(nn * sizeof(int))};
    int rc = -1;
    if (!acc.val || !acc.mark || !acc.touched)
        goto out_free_acc;
    for (int v = 0; v < p->nvars; v++) {
        const struct lmi_var *x = &p->vars[v];
        for (int s = 0; s < x->nscalar; s++)
            for (int blk = 0; blk < p->nlmis; blk++) {
                const struct lmi_lmi *m = &p->lmis[blk];
                acc.n = m->n;
                acc.ntouched = 0;
                for (int t = 0; t < m->nterms; t++)
                    if (m->terms[t].var == v)
                        lmi_term_scalar(p, m, &m->terms[t], s, &acc);
                qsort(acc.touched, (size_t)acc.ntouched, sizeof(int), lmi_int_cmp);
                for (int q = 0; q < acc.ntouched; q++) {
                    int pos = acc.touched[q];
                    double val = acc.val[pos];
                    acc.val[pos] = 0.0;
                    acc.mark[pos] = 0;
                    if (lmi_trip_push(out, x->first + s, blk, pos / m->n, pos % m->n, val))
                        goto out_free_acc;
                }
            }
    }
    rc = 0;
out_free_acc:
    free(acc.val);
    free(acc.mark);
    free(acc.touched);
    return rc;
}

static const char *lmi_status_text(int status)
{
    switch (status) {
    case 0: return "solved";
    case 1: return "CSDP primal infeasible: the objective is unbounded below";
    case 2: return "CSDP dual infeasible: the LMIs are infeasible";
    case 3: return "solved to reduced accuracy";
    case 4: return "maximum iterations reached";
    case 5: return "stuck at edge of primal feasibility";
    case 6: return "stuck at edge of dual feasibility (LMIs nearly infeasible)";
    case 7: return "lack of progress";
    case 8: return "X, Z or the Schur complement O singular";
    case 9: return "NaN or Inf values encountered";
    case 10: return "stopped by user exit";
    default: return "unknown CSDP return code";
    }
}

/*
 * CSDP calls user_exit() once per interior-point iteration (and once more
 * per affine-step test). Its manual invites programs to link their own in
 * place of the library's default, which only returns 0; this one also
 * returns 0 (never stops CSDP) and counts the main-loop calls - those that
 * pass the X of the solve in progress - as the iteration count.
 */
static _Thread_local struct lmi_watch {
    const struct blockrec *x_blocks;
    int iterations;
} *lmi_current_watch;

int user_exit(int n, int k, struct blockmatrix C, double *a, double dobj, double pobj,
              double constant_offset, struct constraintmatrix *constraints,
              struct blockmatrix X, double *y, struct blockmatrix Z, struct paramstruc params)
{
    (void)n, (void)k, (void)C, (void)a, (void)dobj, (void)pobj, (void)constant_offset;
    (void)constraints, (void)y, (void)Z, (void)params;
    if (lmi_current_watch && X.blocks == lmi_current_watch->x_blocks)
        lmi_current_watch->iterations++;
    return 0;
}

/* CSDP 6.2's defaults (its initparams()), set here rather than read, because
 * initparams() and easy_sdp() read ./param.csdp and print at printlevel 1. */
static void lmi_csdp_params(struct paramstruc *prm)
{
    prm->axtol = 1.0e-8;
    prm->atytol = 1.0e-8;
    prm->objtol = 1.0e-8;
    prm->pinftol = 1.0e8;
    prm->dinftol = 1.0e8;
    prm->maxiter = 100;
    prm->minstepfrac = 0.90;
    prm->maxstepfrac = 0.97;
    prm->minstepp = 1.0e-8;
    prm->minstepd = 1.0e-8;
    prm->usexzgap = 1;
    prm->tweakgap = 0;
    prm->affine = 0;
    prm->perturbobj = 1;
    prm->fastmode = 0;
}

/*
 * The setup easy_sdp() does before sdp(), with fixed parameters and
 * printlevel 0: the sparse/dense choice per constraint block, the by-block
 * cross links, the fill structure, the work storage. Entries are already
 * sorted and de-duplicated, so CSDP's sort_entries() and the input checks
 * (which exit() on bad input) are not needed. Returns CSDP's code, or -1 on
 * our own allocation failure. CSDP's own allocation failures exit(205):
 * that is CSDP's behaviour and cannot be intercepted.
 */
static int lmi_csdp_run(int n, int k, struct blockmatrix C, double *a,
                        struct constraintmatrix *constraints, struct blockmatrix X, double *y,
                        struct blockmatrix Z, double *pobj, double *dobj)
{
    int ret = -1;
    struct paramstruc prm;
    lmi_csdp_params(&prm);
    const int printlevel = 0;

    size_t nvec = (size_t)(n > k ? n : k) + 1;
    size_t ldam = (size_t)(k % 2 == 0 ? k + 1 : k); /* CSDP's cache-friendly leading dimension */
    double *vecs = malloc((9 * nvec + 5 * ((size_t)k + 1)) * sizeof *vecs);
    double *o = malloc(ldam * ldam * sizeof *o);
    struct sparseblock **byblocks = calloc((size_t)C.nblocks + 1, sizeof *byblocks);
    struct sparseblock **last = calloc((size_t)C.nblocks + 1, sizeof *last);
    if (!vecs || !o || !byblocks || !last)
        goto out_free_arrays;
    double *wv[8];
    for (int i = 0; i < 8; i++)
        wv[i] = vecs + (size_t)i * nvec;
    double *diag_o = vecs + 8 * nvec;
    double *kv = vecs + 9 * nvec;
    size_t k1 = (size_t)k + 1;
    double *rhs = kv, *dy = kv + k1, *dy1 = kv + 2 * k1, *fp = kv + 3 * k1, *besty = kv + 4 * k1;

    for (int i = 1; i <= k; i++)
        for (struct sparseblock *sb = constraints[i].blocks; sb; sb = sb->next) {
            /* easy_sdp's hand-tuned rule: dense when k^2 nnz^2 > k size^3 / 8
             * and nnz > 5; diagonal blocks are always sparse. */
            double nnz = sb->numentries, kk = k, bs = sb->blocksize;
            sb->issparse = !(kk * kk * nnz * nnz > 0.125 * kk * bs * bs * bs && nnz > 5);
            if (C.blocks[sb->blocknum].blockcategory == DIAG)
                sb->issparse = 1;
            sb->nextbyblock = NULL;
            if (last[sb->blocknum])
                last[sb->blocknum]->nextbyblock = sb;
            else
                byblocks[sb->blocknum] = sb;
            last[sb->blocknum] = sb;
        }

    struct blockmatrix work1, work2, work3, bestx, bestz, cholxinv, cholzinv, zi, dz, dx;
    alloc_mat(C, &work1);
    alloc_mat(C, &work2);
    alloc_mat(C, &work3);
    alloc_mat_packed(C, &bestx);
    alloc_mat_packed(C, &bestz);
    alloc_mat_packed(C, &cholxinv);
    alloc_mat_packed(C, &cholzinv);
    alloc_mat(C, &zi);
    alloc_mat(C, &dz);
    alloc_mat(C, &dx);

    struct constraintmatrix fill;
    makefill(k, C, constraints, &fill, work1, printlevel);

    ret = sdp(n, k, C, a, 0.0, constraints, byblocks, fill, X, y, Z, cholxinv, cholzinv, pobj,
              dobj, work1, work2, work3, wv[0], wv[1], wv[2], wv[3], wv[4], wv[5], wv[6], wv[7],
              diag_o, bestx, besty, bestz, zi, o, rhs, dz, dx, dy, dy1, fp, printlevel, prm);

    for (struct sparseblock *sb = fill.blocks; sb;) {
        struct sparseblock *next = sb->next;
        free(sb->entries);
        free(sb->iindices);
        free(sb->jindices);
        free(sb);
        sb = next;
    }
    free_mat(work1);
    free_mat(work2);
    free_mat(work3);
    free_mat_packed(bestx);
    free_mat_packed(bestz);
    free_mat_packed(cholxinv);
    free_mat_packed(cholzinv);
    free_mat(zi);
    free_mat(dz);
    free_mat(dx);
out_free_arrays:
    free(last);
    free(byblocks);
    free(o);
    free(vecs);
    return ret;
}

static void lmi_result_unsolved(struct lmi_result *res, int status, const char *text)
{
    res->status = status;
    res->status_text = text;
    res->primal_obj = -INFINITY;
    res->dual_obj = -INFINITY;
    res->rel_gap = NAN;
    res->iterations = 0;
}

int lmi_solve(struct lmi_problem *p, struct lmi_result *res, struct ives_err *err)
{
    if (!p || !res)
        return ives_err_set(err, "lmi: solve: %s is NULL", p ? "result" : "problem");
    if (p->nlmis == 0)
        return ives_err_set(err, "lmi: solve: the problem has no LMI");
    int rc = -1;
    struct lmi_trips tr = {0};
    int *cidx = NULL;           /* global y -> CSDP constraint 1..k, 0 unused */
    struct blockmatrix C = {0, NULL}, X = {0, NULL}, Z = {0, NULL};
    double *a = NULL, *y = NULL;
    struct constraintmatrix *constraints = NULL;
    int k = 0, ntot = 0;

    for (int blk = 0; blk < p->nlmis; blk++)
        ntot += p->lmis[blk].n;
    if (lmi_assemble(p, &tr)) {
        ives_err_set(err, "lmi: solve: out of memory assembling the constraint matrices");
        goto out_free_trips;
    }

    cidx = calloc((size_t)p->nscalar + 1, sizeof *cidx);
    if (!cidx) {
        ives_err_set(err, "lmi: solve: out of memory");
        goto out_free_trips;
    }
    for (size_t i = 0; i < tr.n; i++)
        cidx[tr.t[i].y] = 1;
    /* An entry in no LMI is free: with a nonzero cost the objective is
     * unbounded below (CSDP's primal infeasible, code 1); with none it is
     * irrelevant, left out of the SDP and set to 0. */
    for (int v = 0; v < p->nvars; v++) {
        struct lmi_var *x = &p->vars[v];
        for (int s = 0; s < x->nscalar; s++) {
            if (cidx[x->first + s] || x->objc[s] == 0.0)
                continue;
            lmi_result_unsolved(res, 1, "objective unbounded below: a variable entry with "
                                        "nonzero cost appears in no LMI");
            rc = 0;
            goto out_free_cidx;
        }
    }
    for (int s = 0; s < p->nscalar; s++)
        if (cidx[s])
            cidx[s] = ++k;
    if (k == 0) {
        ives_err_set(err, "lmi: solve: no variable appears in any LMI");
        goto out_free_cidx;
    }

    a = calloc((size_t)k + 1, sizeof *a);
    constraints = calloc((size_t)k + 1, sizeof *constraints);
    C.blocks = calloc((size_t)p->nlmis + 1, sizeof *C.blocks);
    if (!a || !constraints || !C.blocks) {
        ives_err_set(err, "lmi: solve: out of memory");
        goto out_free_csdp;
    }
    C.nblocks = p->nlmis;
    for (int v = 0; v < p->nvars; v++) {
        const struct lmi_var *x = &p->vars[v];
        for (int s = 0; s < x->nscalar; s++)
            if (cidx[x->first + s])
                a[cidx[x->first + s]] = x->objc[s];
    }
    for (int blk = 0; blk < p->nlmis; blk++) {
        const struct lmi_lmi *m = &p->lmis[blk];
        struct blockrec *b = &C.blocks[blk + 1];
        int n = m->n;
        b->blocksize = n;
        if (n == 1) {
            b->blockcategory = DIAG;
            b->data.vec = malloc(2 * sizeof *b->data.vec);
            if (!b->data.vec)
                goto out_nomem;
            b->data.vec[1] = m->f0[0] + m->margin;
        } else {
            b->blockcategory = MATRIX;
            b->data.mat = malloc((size_t)n * (size_t)n * sizeof *b->data.mat);
            if (!b->data.mat)
                goto out_nomem;
            for (int i = 0; i < n; i++) /* column-major; f0 is symmetric */
                for (int j = 0; j < n; j++)
                    b->data.mat[(size_t)j * (size_t)n + (size_t)i] =
                        m->f0[i * n + j] + (i == j ? m->margin : 0.0);
        }
    }
    /* One sparseblock per (constraint, LMI), linked in increasing block
     * order; A_k = -dF/dy_k. */
    {
        struct sparseblock *tail = NULL;
        for (size_t r = 0; r < tr.n;) {
            size_t e = r;
            while (e < tr.n && tr.t[e].y == tr.t[r].y && tr.t[e].blk == tr.t[r].blk)
                e++;
            int ci = cidx[tr.t[r].y], ne = (int)(e - r);
            struct sparseblock *sb = calloc(1, sizeof *sb);
            if (!sb)
                goto out_nomem;
            if (!constraints[ci].blocks)
                constraints[ci].blocks = sb;
            else
                tail->next = sb;
            tail = sb;
            sb->entries = malloc(((size_t)ne + 1) * sizeof *sb->entries);
            sb->iindices = malloc(((size_t)ne + 1) * sizeof *sb->iindices);
            sb->jindices = malloc(((size_t)ne + 1) * sizeof *sb->jindices);
            if (!sb->entries || !sb->iindices || !sb->jindices)
                goto out_nomem;
            sb->numentries = ne;
            sb->blocknum = tr.t[r].blk + 1;
            sb->blocksize = p->lmis[tr.t[r].blk].n;
            sb->constraintnum = ci;
            for (int q = 0; q < ne; q++) {
                sb->iindices[q + 1] = tr.t[r + (size_t)q].i;
                sb->jindices[q + 1] = tr.t[r + (size_t)q].j;
                sb->entries[q + 1] = -tr.t[r + (size_t)q].v;
            }
            r = e;
        }
    }
    free(tr.t);
    tr.t = NULL;

    initsoln(ntot, k, C, a, constraints, &X, &y, &Z);
    struct lmi_watch watch = {.x_blocks = X.blocks, .iterations = 0};
    lmi_current_watch = &watch;
    double pobj = 0.0, dobj = 0.0;
    int ret = lmi_csdp_run(ntot, k, C, a, constraints, X, y, Z, &pobj, &dobj);
    lmi_current_watch = NULL;
    if (ret < 0) {
        ives_err_set(err, "lmi: solve: out of memory for CSDP work storage");
        goto out_free_csdp;
    }
    res->status = ret;
    res->status_text = lmi_status_text(ret);
    res->primal_obj = pobj;
    res->dual_obj = dobj;
    res->rel_gap = fabs(pobj - dobj) / (1.0 + fabs(pobj) + fabs(dobj));
    res->iterations = watch.iterations;
    for (int v = 0; v < p->nvars; v++) {
        struct lmi_var *x = &p->vars[v];
        for (int i = 0; i < x->rows; i++)
            for (int j = 0; j < x->cols; j++) {
                int s = !x->sym ? i * x->cols + j
                        : i <= j ? lmi_sym_index(x->rows, i, j)
                                 : lmi_sym_index(x->rows, j, i);
                int ci = cidx[x->first + s];
                x->value[i * x->cols + j] = ci ? y[ci] : 0.0;
            }
    }
    rc = 0;
    goto out_free_csdp;

out_nomem:
    ives_err_set(err, "lmi: solve: out of memory building the CSDP problem");
out_free_csdp:
    /* free_prob frees y, a, C, X, Z and every constraint block; it accepts
     * the empty X, Z, y of an early exit. */
    free_prob(ntot, k, C, a, constraints, X, y, Z);
out_free_cidx:
    free(cidx);
out_free_trips:
    free(tr.t);
    return rc;
}
