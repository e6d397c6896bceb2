/*
 * lmi_sdp: linear matrix inequalities in matrix variables, solved as a
 * semidefinite program by CSDP (libsdp). A problem has variables (symmetric
 * or full matrices), a linear objective to minimise, and LMIs
 *   F(vars) = F0 + sum of terms  <=  -margin I   (negative semidefinite),
 * each LMI a symmetric block matrix whose blocks are sums of terms
 *   scale * L * V * R   or   scale * L * V^T * R   (V a variable, L, R constant)
 * and constants. The problem goes to CSDP in its dual form: every scalar
 * entry of every variable is one dual variable y_k, and each LMI is one block
 * of the dual slack Z = -F(y) - margin I >= 0.
 */
#ifndef LMI_SDP_H
#define LMI_SDP_H

#include <stdbool.h>

#include "ives_err.h"

struct lmi_problem;

struct lmi_result {
    int status;          /* CSDP's return code: 0 success, 1 primal infeasible, 2 dual infeasible, 3 partial, ... */
    const char *status_text;
    double primal_obj;   /* CSDP's primal objective */
    double dual_obj;     /* = the minimised objective */
    double rel_gap;      /* |pobj - dobj| / (1 + |pobj| + |dobj|) */
    int iterations;      /* CSDP interior-point iterations (counted via its user_exit hook); 0 if CSDP was not called, -1 if not known */
};

int lmi_problem_create(struct lmi_problem **out, struct ives_err *err);
void lmi_problem_free(struct lmi_problem *p);

/* Variables; return an id >= 0, or -1 with err set. */
int lmi_var_sym(struct lmi_problem *p, int n, const char *name, struct ives_err *err);
int lmi_var_full(struct lmi_problem *p, int rows, int cols, const char *name, struct ives_err *err);

/* Adds coef * trace(C^T V) to the objective (C rows x cols of V, row-major;
 * C == NULL means all ones on the diagonal for a square V, i.e. trace(V)). */
int lmi_objective(struct lmi_problem *p, int var, const double *c, double coef, struct ives_err *err);

/* A new LMI with `nblocks` diagonal blocks of the given sizes; returns its id.
 * The LMI asks F <= -margin I. */
int lmi_new(struct lmi_problem *p, int nblocks, const int *block_sizes, double margin,
            struct ives_err *err);

/* A constant factor of a term: rows x cols, row-major. m == NULL means the
 * identity; rows/cols may then be 0 (taken from the variable and block) or
 * must match them, so a caller can still state the size it expects. */
struct lmi_factor {
    const double *m;
    int rows, cols;
};

/* One term scale * L * op(V) * R, op(V) = V or V^T: a struct rather than
 * positional arguments so call sites name each part (the two factors and the
 * flags are otherwise easy to swap unnoticed). */
struct lmi_operand {
    struct lmi_factor l; /* block rows x op(V) rows */
    int var;
    bool transpose;      /* op(V) = V^T */
    struct lmi_factor r; /* op(V) cols x block cols */
    double scale;
    bool symmetrise;     /* bi == bj only: add the term plus its transpose */
};

/*
 * Adds op->scale * L * op(V) * R to block (bi, bj) of LMI `lmi` (and, for
 * bi != bj, its transpose to block (bj, bi); for bi == bj, the term plus its
 * transpose when op->symmetrise is true, e.g. sym(A X) = A X + X A^T).
 * L is (block_rows x op(V) rows), R is (op(V) cols x block_cols), row-major;
 * l.m == NULL or r.m == NULL means the identity (sizes must then agree; that
 * factor's rows/cols may then be 0). `symmetrise` is ignored for bi != bj
 * (the mirror is always added). A bi == bj term without `symmetrise` must be
 * symmetric for every value of V (checked). The factors are copied.
 */
int lmi_term(struct lmi_problem *p, int lmi, int bi, int bj, const struct lmi_operand *op,
             struct ives_err *err);

/* Adds scale * v * I to the diagonal block bi, v a 1 x 1 variable (e.g.
 * -gamma I with scale -1): one identity-selecting lmi_term per row. */
int lmi_term_eye(struct lmi_problem *p, int lmi, int bi, int var, double scale,
                 struct ives_err *err);

/* Adds scale * C (block rows x block cols, row-major) to block (bi, bj) (its
 * transpose to (bj, bi) when bi != bj; C must be symmetric when bi == bj). */
int lmi_const(struct lmi_problem *p, int lmi, int bi, int bj, const double *c, double scale,
              struct ives_err *err);

/* Solves with CSDP, quietly. Fails (err) only on a usage or memory error;
 * an infeasible problem is reported in res->status: 2 = the LMIs are
 * infeasible, 1 = the objective is unbounded below (also set, without
 * calling CSDP, when an entry with nonzero cost appears in no LMI; then
 * the objectives are -inf and rel_gap NaN). The variable values are set
 * from CSDP's returned y whatever the status (meaningful for 0 and 3). */
int lmi_solve(struct lmi_problem *p, struct lmi_result *res, struct ives_err *err);

/* The value of a variable after lmi_solve (row-major, rows x cols). */
const double *lmi_value(const struct lmi_problem *p, int var);

/*
 * Evaluates LMI `lmi` at the solved (or any assigned) values: fills f (n x n,
 * row-major, n = total size) with F(vars). Used by the tests to check the
 * solution independently with eigenvalues. f == NULL: only sets *n.
 */
int lmi_evaluate(const struct lmi_problem *p, int lmi, double *f, int *n, struct ives_err *err);

/*
 * A posteriori check of LMI `lmi` at the current values: the largest
 * eigenvalue of F (LAPACKE dsyev), and optionally the largest |eigenvalue|
 * as its scale. The LMI holds when *max_eig <= -margin. CSDP's status alone
 * does not guarantee this: its tolerances are relative to ||F0 + margin I||,
 * so on badly scaled LMIs a "solved" point can violate the LMI by about
 * 1e-8 (1 + ||F0 + margin I||_F) (see docs/controller.md).
 */
int lmi_max_eig(const struct lmi_problem *p, int lmi, double *max_eig, double *max_abs_eig,
                struct ives_err *err);

/* Overrides a variable's value (tests, or evaluating a given point). */
int lmi_set_value(struct lmi_problem *p, int var, const double *v, struct ives_err *err);

#endif
