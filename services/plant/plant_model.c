/*
 * plant_model: quarter-car structures (paper eqs. 19, 20, 21) and the wheel's
 * rotation with the vehicle's forward motion (eq. 10), integrated with
 * SUNDIALS: ARKODE's explicit Runge-Kutta (ERKStep, order 4, the default) or
 * CVODE's BDF with the analytic Jacobian (plant.integrator; docs/model.md,
 * "The plant's integrator").
 *
 * The n = 4 (passive: s, ams, mr, t) or 5 (DVAS: s, mr, ms, ax, t) vertical
 * DOFs and the wheel make up the state; its layout and units are documented
 * once, at the PLANT_* slot macros below. Forces in N, torques in N*m. The
 * equations are written out one by one as printed (with the sign conventions
 * of docs/model.md); plant_linear_matrices() builds M, K, C separately so the
 * tests can check the right-hand side against them.
 */
#include "plant_model.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_types.h>
#include <sundials/sundials_version.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>


#define PLANT_NEXTRA 3 /* omega, v, x */
#define PLANT_NMAX (2 * PLANT_MAX_DOF + PLANT_NEXTRA)

/*
 * State layout y = [z_0 .. z_{n-1}, zdot_0 .. zdot_{n-1}, omega, v, x]: the
 * slots (indices into y, ydot and the rows and columns of the Jacobian), named
 * as SUNDIALS' examples name them with Ith. n is the number of vertical DOFs
 * (m->ndof, 4 or 5), not the state length m->n = 2 n + PLANT_NEXTRA.
 *   PLANT_Z(j)        j         z_j     displacement of DOF j      m
 *   PLANT_ZDOT(n, j)  n + j     zdot_j  velocity of DOF j          m/s
 *   PLANT_OMEGA(n)    2 n       omega   wheel angular speed        rad/s
 *   PLANT_V(n)        2 n + 1   v       forward speed              m/s
 *   PLANT_X(n)        2 n + 2   x       distance travelled         m
 */
#define PLANT_Z(j) (j)
#define PLANT_ZDOT(n, j) ((n) + (j))
#define PLANT_OMEGA(n) (2 * (n))
#define PLANT_V(n) (2 * (n) + 1)
#define PLANT_X(n) (2 * (n) + 2)

/* DOF indices. */
enum { PS_S = 0, PS_AMS = 1, PS_MR = 2, PS_T = 3 };            /* passive, eq. 19 */
enum { DV_S = 0, DV_MR = 1, DV_MS = 2, DV_AX = 3, DV_T = 4 };  /* DVAS, eqs. 20-21 */

struct plant_model {
    enum plant_structure structure;
    struct plant_params p;
    struct wheel_params w;
    bool uemf;
    double air_gap_m;
    double static_load_n;
    int ndof;
    int n;           /* state length */
    double mass[PLANT_MAX_DOF];
    double minv_k[PLANT_MAX_DOF * PLANT_MAX_DOF]; /* M^-1 K, for the Jacobian */
    double minv_c[PLANT_MAX_DOF * PLANT_MAX_DOF]; /* M^-1 C */

    int64_t t_ns;
    double h_last;   /* BDF: last CVODE step, reused as the first step after a reinit */
    long n_steps, n_jac; /* the integrator's steps (summed over CVODE's reinits), Jacobians */
    long n_rhs;      /* right-hand side evaluations, counted here */
    bool erk_stale;  /* ERK: its state is not m->y (created, or set from outside) */

    bool hold_inputs; /* a block that ends before the step holds its last sample (real time) */

    /* The actuator limit: a command beyond +-u_max_n is clamped to it
     * (INFINITY: none), and the commands are counted, each sample once. */
    double u_max_n;
    uint64_t applied, clamped;
    int64_t cmd_t_ns;  /* stamp of the last command applied (INT64_MIN: none yet) */

    /* Inputs held during the current step (valid only inside plant_step). */
    const struct ives_srm_block *srm;
    const struct ives_tire_block *tire;
    double u_n;

    SUNContext sunctx;
    N_Vector y;
    SUNMatrix jac_mat;
    SUNLinearSolver ls;
    void *cvode;     /* plant.integrator = bdf */
    void *erk;       /* plant.integrator = erk */

    struct ives_err rhs_err; /* why the right-hand side failed, if it did */
    bool rhs_failed;
};

/* Everything the right-hand side computes at (t, y), for the outputs too. */
struct plant_forces {
    double ftz_n, dftz_dz, dftz_dzdot; /* contact force and its slopes */
    double fu_n, dfu_deps;             /* UEMF on the stator */
    double fx_n;
    double torque_nm;
    double zr_m;
    double mu_lin;                     /* F_x / F_tz */
};

int plant_dof(enum plant_structure s)
{
    return s == PLANT_PASSIVE ? 4 : 5;
}

const char *plant_dof_name(enum plant_structure s, int j)
{
    static const char *const passive[] = {"s", "ams", "mr", "t"};
    static const char *const dvas[] = {"s", "mr", "ms", "ax", "t"};
    if (j < 0 || j >= plant_dof(s))
        return "?";
    return s == PLANT_PASSIVE ? passive[j] : dvas[j];
}

int plant_tire_dof(enum plant_structure s)
{
    return s == PLANT_PASSIVE ? PS_T : DV_T;
}

static int rotor_dof(enum plant_structure s)
{
    return s == PLANT_PASSIVE ? PS_MR : DV_MR;
}

static int stator_dof(enum plant_structure s)
{
    return s == PLANT_PASSIVE ? PS_AMS : DV_MS;
}

/* Adds a spring/damper of value v between DOFs a and b (b < 0: ground). */
static void add_link(double *mat, int n, int a, int b, double v)
{
    mat[a * n + a] += v;
    if (b >= 0) {
        mat[b * n + b] += v;
        mat[a * n + b] -= v;
        mat[b * n + a] -= v;
    }
}

void plant_linear_matrices(enum plant_structure s, const struct plant_params *p,
                           double *mass, double *stiff, double *damp)
{
    int n = plant_dof(s);
    memset(mass, 0, sizeof(double) * (size_t)(n * n));
    memset(stiff, 0, sizeof(double) * (size_t)(n * n));
    memset(damp, 0, sizeof(double) * (size_t)(n * n));
    if (s == PLANT_PASSIVE) {
        mass[PS_S * n + PS_S] = p->m_s;
        mass[PS_AMS * n + PS_AMS] = p->m_ams;
        mass[PS_MR * n + PS_MR] = p->m_mr;
        mass[PS_T * n + PS_T] = p->m_t;
        add_link(stiff, n, PS_S, PS_AMS, p->k_s);
        add_link(damp, n, PS_S, PS_AMS, p->c_s);
        add_link(stiff, n, PS_AMS, PS_MR, p->k_b);
        add_link(stiff, n, PS_MR, PS_T, p->k_t);
        add_link(damp, n, PS_MR, PS_T, p->c_t);
    } else {
        mass[DV_S * n + DV_S] = p->m_s;
        mass[DV_MR * n + DV_MR] = p->m_mr;
        mass[DV_MS * n + DV_MS] = p->m_ms;
        mass[DV_AX * n + DV_AX] = p->m_ax;
        mass[DV_T * n + DV_T] = p->m_t;
        add_link(stiff, n, DV_S, DV_AX, p->k_s);
        add_link(damp, n, DV_S, DV_AX, p->c_s);
        add_link(stiff, n, DV_MR, DV_MS, p->k_b);
        add_link(stiff, n, DV_MS, DV_AX, p->k_d);
        add_link(damp, n, DV_MS, DV_AX, p->c_d);
        add_link(stiff, n, DV_AX, DV_T, p->k_t);
        add_link(damp, n, DV_AX, DV_T, p->c_t);
    }
}

void plant_eq23_matrices(const struct plant_params *p, double *a, double *bw, double *bu)
{
    /* State (eq. 22): [zd_s, zd_mr, zd_ms, zd_ax, zd_t, z_ax-z_s, z_ms-z_mr, z_ax-z_ms, z_ax-z_t]. */
    enum { VS, VMR, VMS, VAX, VT, RS, ECC, DV, TD };
    const int n = IVES_NSTATE22;
    memset(a, 0, sizeof(double) * (size_t)(n * n));
    memset(bw, 0, sizeof(double) * (size_t)(n * 2));
    memset(bu, 0, sizeof(double) * (size_t)n);
#define A(i, j) a[(i) * n + (j)]
    /* m_s: zdd_s = [k_s (z_ax - z_s) + c_s (zd_ax - zd_s) + u] / m_s */
    A(VS, VS) = -p->c_s / p->m_s;
    A(VS, VAX) = p->c_s / p->m_s;
    A(VS, RS) = p->k_s / p->m_s;
    /* m_mr: zdd_mr = [k_b (z_ms - z_mr) - F_u] / m_mr */
    A(VMR, ECC) = p->k_b / p->m_mr;
    /* m_ms: zdd_ms = [k_d (z_ax - z_ms) + c_d (zd_ax - zd_ms) - k_b (z_ms - z_mr) + F_u] / m_ms */
    A(VMS, VMS) = -p->c_d / p->m_ms;
    A(VMS, VAX) = p->c_d / p->m_ms;
    A(VMS, ECC) = -p->k_b / p->m_ms;
    A(VMS, DV) = p->k_d / p->m_ms;
    /* m_ax: zdd_ax = [-k_d (z_ax-z_ms) - c_d (zd_ax-zd_ms) - k_t (z_ax-z_t) - c_t (zd_ax-zd_t)
     *                 - k_s (z_ax-z_s) - c_s (zd_ax-zd_s) - u] / m_ax */
    A(VAX, VS) = p->c_s / p->m_ax;
    A(VAX, VMS) = p->c_d / p->m_ax;
    A(VAX, VAX) = -(p->c_d + p->c_s + p->c_t) / p->m_ax;
    A(VAX, VT) = p->c_t / p->m_ax;
    A(VAX, RS) = -p->k_s / p->m_ax;
    A(VAX, DV) = -p->k_d / p->m_ax;
    A(VAX, TD) = -p->k_t / p->m_ax;
    /* m_t: zdd_t = [k_t (z_ax - z_t) + c_t (zd_ax - zd_t) + dF_tz] / m_t (row 5 of eq. 23
     * with the sign of c_t corrected, READING-NOTES) */
    A(VT, VAX) = p->c_t / p->m_t;
    A(VT, VT) = -p->c_t / p->m_t;
    A(VT, TD) = p->k_t / p->m_t;
    /* deflections */
    A(RS, VS) = -1.0;
    A(RS, VAX) = 1.0;
    A(ECC, VMR) = -1.0;
    A(ECC, VMS) = 1.0;
    A(DV, VMS) = -1.0;
    A(DV, VAX) = 1.0;
    A(TD, VAX) = 1.0;
    A(TD, VT) = -1.0;
#undef A
    /* w1 = contact force deviation (up on the tyre), w2 = F_u (stator +, rotor -) */
    bw[VT * 2 + 0] = 1.0 / p->m_t;
    bw[VMR * 2 + 1] = -1.0 / p->m_mr;
    bw[VMS * 2 + 1] = 1.0 / p->m_ms;
    /* +u on the body, -u on the axle */
    bu[VS] = 1.0 / p->m_s;
    bu[VAX] = -1.0 / p->m_ax;
}

/* Inputs at time t (s) from the held blocks, and the coupling forces. */
static int plant_coupling(struct plant_model *m, double t, const double *y,
                          struct plant_forces *f, struct ives_err *err)
{
    const int n = m->ndof;
    const int it = plant_tire_dof(m->structure);
    const double z_t = y[PLANT_Z(it)], zd_t = y[PLANT_ZDOT(n, it)];
    const double omega = y[PLANT_OMEGA(n)], v = y[PLANT_V(n)];
    memset(f, 0, sizeof *f);

    const struct ives_tire_block *tb = m->tire;
    if (tb) {
        /* one search for the sample pair serves every channel of the block */
        int j0, j1;
        double q;
        ives_block_locate(tb->count, (double)tb->t_ns * 1e-9, tb->dt_s, t, &j0, &j1, &q);
#define LERP(ch) (tb->ch[j0] + q * (tb->ch[j1] - tb->ch[j0]))
        double fz = LERP(fz_n), kz = LERP(dfz_dz), cz = LERP(dfz_dzdot);
        double zr = LERP(z_ref_m), zdr = LERP(zdot_ref_mps);
        double lin = fz + kz * (z_t - zr) + cz * (zd_t - zdr);
        f->zr_m = LERP(zr_m);
#undef LERP
        if (lin > 0.0) {
            f->ftz_n = lin;
            f->dftz_dz = kz;
            f->dftz_dzdot = cz;
        }
        f->mu_lin = tb->mu_x + tb->dmu_domega * (omega - tb->omega_ref) + tb->dmu_dv * (v - tb->v_ref);
        f->fx_n = f->ftz_n * f->mu_lin;
    } else {
        /* No tyre: the static load is carried as if the road were rigid. */
        f->ftz_n = m->static_load_n;
    }

    const struct ives_srm_block *sb = m->srm;
    if (sb) {
        int j0, j1;
        double frac;
        ives_block_locate(sb->count, (double)sb->t_ns * 1e-9, sb->dt_s, t, &j0, &j1, &frac);
        f->torque_nm = sb->torque_nm[j0] + frac * (sb->torque_nm[j1] - sb->torque_nm[j0]);
        if (m->uemf) {
            double radial[IVES_NPHASE];
            for (int k = 0; k < IVES_NPHASE; k++)
                radial[k] = sb->radial_nm[j0][k] + frac * (sb->radial_nm[j1][k] - sb->radial_nm[j0][k]);
            double eps = y[PLANT_Z(rotor_dof(m->structure))] - y[PLANT_Z(stator_dof(m->structure))];
            if (ives_uemf_vertical(radial, eps, m->air_gap_m, &f->fu_n, &f->dfu_deps, err) < 0)
                return -1;
        }
    }
    return 0;
}

/* The equations of motion as printed (eqs. 19-21, 10), one line per mass. */
static void plant_derivatives(const struct plant_model *m, const double *y,
                              const struct plant_forces *f, double *yd)
{
    const struct plant_params *p = &m->p;
    const int n = m->ndof;
    const double *z = &y[PLANT_Z(0)], *zd = &y[PLANT_ZDOT(n, 0)];
    double *zdd = &yd[PLANT_ZDOT(n, 0)];
    const double dftz = f->ftz_n - m->static_load_n; /* contact force deviation, up */

    for (int j = 0; j < n; j++)
        yd[PLANT_Z(j)] = zd[j];

    if (m->structure == PLANT_PASSIVE) {
        /* eq. 19, with F_u on the stator (+) and rotor (-): see docs/model.md */
        zdd[PS_S] = (-p->k_s * (z[PS_S] - z[PS_AMS]) - p->c_s * (zd[PS_S] - zd[PS_AMS])) / p->m_s;
        zdd[PS_AMS] = (-p->k_s * (z[PS_AMS] - z[PS_S]) - p->c_s * (zd[PS_AMS] - zd[PS_S])
                       - p->k_b * (z[PS_AMS] - z[PS_MR]) + f->fu_n) / p->m_ams;
        zdd[PS_MR] = (-p->k_t * (z[PS_MR] - z[PS_T]) - p->c_t * (zd[PS_MR] - zd[PS_T])
                      - p->k_b * (z[PS_MR] - z[PS_AMS]) - f->fu_n) / p->m_mr;
        zdd[PS_T] = (-p->k_t * (z[PS_T] - z[PS_MR]) - p->c_t * (zd[PS_T] - zd[PS_MR]) + dftz) / p->m_t;
    } else {
        /* eq. 20 (u = 0) and eq. 21, +u on the body and -u on the axle */
        double u = m->structure == PLANT_ASS_DVAS ? m->u_n : 0.0;
        zdd[DV_S] = (-p->k_s * (z[DV_S] - z[DV_AX]) - p->c_s * (zd[DV_S] - zd[DV_AX]) + u) / p->m_s;
        zdd[DV_MR] = (-p->k_b * (z[DV_MR] - z[DV_MS]) - f->fu_n) / p->m_mr;
        zdd[DV_MS] = (-p->k_d * (z[DV_MS] - z[DV_AX]) - p->c_d * (zd[DV_MS] - zd[DV_AX])
                      - p->k_b * (z[DV_MS] - z[DV_MR]) + f->fu_n) / p->m_ms;
        zdd[DV_AX] = (-p->k_d * (z[DV_AX] - z[DV_MS]) - p->c_d * (zd[DV_AX] - zd[DV_MS])
                      - p->k_t * (z[DV_AX] - z[DV_T]) - p->c_t * (zd[DV_AX] - zd[DV_T])
                      - p->k_s * (z[DV_AX] - z[DV_S]) - p->c_s * (zd[DV_AX] - zd[DV_S]) - u) / p->m_ax;
        zdd[DV_T] = (-p->k_t * (z[DV_T] - z[DV_AX]) - p->c_t * (zd[DV_T] - zd[DV_AX]) + dftz) / p->m_t;
    }

    /* eq. 10: I_t omega' = T - F_x R_t - M_r, M_r = mu R_t F_z, F_z = F_tz */
    const struct wheel_params *w = &m->w;
    double omega = y[PLANT_OMEGA(n)], v = y[PLANT_V(n)];
    double m_r = w->mu_rr * w->r_t * f->ftz_n * (omega >= 0.0 ? 1.0 : -1.0);
    yd[PLANT_OMEGA(n)] = (f->torque_nm - f->fx_n * w->r_t - m_r) / w->i_t;
    /* forward motion of the quarter vehicle: F_x against aerodynamic drag */
    double drag = 0.5 * w->rho_air * w->cda_m2 * v * fabs(v);
    yd[PLANT_V(n)] = (f->fx_n - drag) / w->m_quarter;
    yd[PLANT_X(n)] = v;
}

static int plant_rhs(sunrealtype t, N_Vector yv, N_Vector ydv, void *user)
{
    struct plant_model *m = user;
    m->n_rhs++;
    const double *y = N_VGetArrayPointer(yv);
    struct plant_forces f;
    if (plant_coupling(m, t, y, &f, &m->rhs_err) < 0) {
        m->rhs_failed = true;
        return -1;
    }
    plant_derivatives(m, y, &f, N_VGetArrayPointer(ydv));
    return 0;
}

static int plant_jac(sunrealtype t, N_Vector yv, N_Vector fy, SUNMatrix jm, void *user,
                     N_Vector tmp1, N_Vector tmp2, N_Vector tmp3)
{
    (void)fy; (void)tmp1; (void)tmp2; (void)tmp3;
    struct plant_model *m = user;
    const double *y = N_VGetArrayPointer(yv);
    const int n = m->ndof;
    struct plant_forces f;
    if (plant_coupling(m, t, y, &f, &m->rhs_err) < 0) {
        m->rhs_failed = true;
        return -1;
    }
    SUNMatZero(jm);
#define J(i, j) SM_ELEMENT_D(jm, (i), (j))
    for (int i = 0; i < n; i++) {
        J(PLANT_Z(i), PLANT_ZDOT(n, i)) = 1.0;
        for (int j = 0; j < n; j++) {
            J(PLANT_ZDOT(n, i), PLANT_Z(j)) = -m->minv_k[i * n + j];
            J(PLANT_ZDOT(n, i), PLANT_ZDOT(n, j)) = -m->minv_c[i * n + j];
        }
    }
    const int it = plant_tire_dof(m->structure);
    const int ir = rotor_dof(m->structure), is = stator_dof(m->structure);
    /* contact: dF_tz/dz_t, dF_tz/dzdot_t on the tyre row */
    J(PLANT_ZDOT(n, it), PLANT_Z(it)) += f.dftz_dz / m->p.m_t;
    J(PLANT_ZDOT(n, it), PLANT_ZDOT(n, it)) += f.dftz_dzdot / m->p.m_t;
    /* UEMF: eps = z_r - z_s; stator gets +F_u, rotor -F_u */
    double ms = m->structure == PLANT_PASSIVE ? m->p.m_ams : m->p.m_ms;
    J(PLANT_ZDOT(n, is), PLANT_Z(ir)) += f.dfu_deps / ms;
    J(PLANT_ZDOT(n, is), PLANT_Z(is)) -= f.dfu_deps / ms;
    J(PLANT_ZDOT(n, ir), PLANT_Z(ir)) -= f.dfu_deps / m->p.m_mr;
    J(PLANT_ZDOT(n, ir), PLANT_Z(is)) += f.dfu_deps / m->p.m_mr;
    /* wheel and forward motion */
    const struct wheel_params *w = &m->w;
    double v = y[PLANT_V(n)], omega = y[PLANT_OMEGA(n)];
    double sgn = omega >= 0.0 ? 1.0 : -1.0;
    double dfx_domega = 0.0, dfx_dv = 0.0;
    if (m->tire && f.ftz_n > 0.0) {
        dfx_domega = f.ftz_n * m->tire->dmu_domega;
        dfx_dv = f.ftz_n * m->tire->dmu_dv;
    }
    /* F_x and M_r depend on F_tz, hence on z_t and zdot_t */
    double dfx_dftz = f.mu_lin;
    double dmr_dftz = w->mu_rr * w->r_t * sgn;
    J(PLANT_OMEGA(n), PLANT_Z(it)) = (-dfx_dftz * w->r_t - dmr_dftz) * f.dftz_dz / w->i_t;
    J(PLANT_OMEGA(n), PLANT_ZDOT(n, it)) = (-dfx_dftz * w->r_t - dmr_dftz) * f.dftz_dzdot / w->i_t;
    J(PLANT_OMEGA(n), PLANT_OMEGA(n)) = -dfx_domega * w->r_t / w->i_t;
    J(PLANT_OMEGA(n), PLANT_V(n)) = -dfx_dv * w->r_t / w->i_t;
    J(PLANT_V(n), PLANT_Z(it)) = dfx_dftz * f.dftz_dz / w->m_quarter;
    J(PLANT_V(n), PLANT_ZDOT(n, it)) = dfx_dftz * f.dftz_dzdot / w->m_quarter;
    J(PLANT_V(n), PLANT_OMEGA(n)) = dfx_domega / w->m_quarter;
    J(PLANT_V(n), PLANT_V(n)) = (dfx_dv - w->rho_air * w->cda_m2 * fabs(v)) / w->m_quarter;
    J(PLANT_X(n), PLANT_V(n)) = 1.0;
#undef J
    return 0;
}

/* Names the CVODE call that failed. */
static int cvode_check(int flag, const char *call, struct ives_err *err)
{
    if (flag < 0)
        return ives_err_set(err, "plant: %s failed: %s (flag %d)", call,
                            CVodeGetReturnFlagName(flag), flag);
    return 0;
}

/* ARKODE 7.1 moved the calls every stepper shares to ARKode*; before, each
 * stepper had its own (ERKStep*). ERKStepCreate and ERKStepSetTableNum stay. */
#if SUNDIALS_VERSION_MAJOR > 7 || (SUNDIALS_VERSION_MAJOR == 7 && SUNDIALS_VERSION_MINOR >= 1)
#define PLANT_ARK(call) ARKode##call
#else
#define PLANT_ARK(call) ERKStep##call
#endif

static int ark_check(int flag, const char *call, struct ives_err *err)
{
    if (flag >= 0)
        return 0;
    return ives_err_set(err, "plant: %s failed: %s (flag %d)", call, PLANT_ARK(GetReturnFlagName)(flag), flag);
}

#if SUNDIALS_VERSION_MAJOR < 7
static void plant_quiet_errors(int error_code, const char *module, const char *function, char *msg,
                               void *user)
{
    (void)error_code; (void)module; (void)function; (void)msg; (void)user;
}
#endif

static int plant_validate(const struct plant_params *p, const struct wheel_params *w,
                          enum plant_structure s, struct ives_err *err)
{
    const struct { const char *key; double v; bool positive; } vals[] = {
        {"plant.m_s", p->m_s, true}, {"plant.m_ams", p->m_ams, s == PLANT_PASSIVE},
        {"plant.m_mr", p->m_mr, true}, {"plant.m_ms", p->m_ms, s != PLANT_PASSIVE},
        {"plant.m_ax", p->m_ax, s != PLANT_PASSIVE}, {"plant.m_t", p->m_t, true},
        {"plant.k_s", p->k_s, true}, {"plant.c_s", p->c_s, false},
        {"plant.k_b", p->k_b, true}, {"plant.k_d", p->k_d, s != PLANT_PASSIVE},
        {"plant.c_d", p->c_d, false}, {"plant.k_t", p->k_t, true}, {"plant.c_t", p->c_t, false},
        {"plant.rtol", p->rtol, true}, {"plant.atol_m", p->atol_m, true},
        {"wheel.r_t", w->r_t, true}, {"wheel.mu_rr", w->mu_rr, false},
        {"wheel.i_t", w->i_t, true}, {"wheel.m_quarter", w->m_quarter, true},
        {"wheel.cda_m2", w->cda_m2, false}, {"wheel.rho_air", w->rho_air, false},
    };
    for (size_t i = 0; i < sizeof vals / sizeof vals[0]; i++) {
        if (!ives_finite(vals[i].v))
            return ives_err_set(err, "%s: value is not finite", vals[i].key);
        if (vals[i].positive ? !(vals[i].v > 0.0) : vals[i].v < 0.0)
            return ives_err_set(err, "%s = %g: must be %s", vals[i].key, vals[i].v,
                                vals[i].positive ? "> 0" : ">= 0");
    }
    return 0;
}

/* CVODE's BDF with Newton on the dense analytic Jacobian (plant_jac). */
static int plant_bdf_create(struct plant_model *m, double t0, N_Vector atol, struct ives_err *err)
{
    m->cvode = CVodeCreate(CV_BDF, m->sunctx);
    if (!m->cvode)
        return ives_err_set(err, "plant: CVodeCreate failed");
#if SUNDIALS_VERSION_MAJOR < 7
    if (cvode_check(CVodeSetErrHandlerFn(m->cvode, plant_quiet_errors, NULL), "CVodeSetErrHandlerFn", err) < 0)
        return -1;
#endif
    if (cvode_check(CVodeInit(m->cvode, plant_rhs, t0, m->y), "CVodeInit", err) < 0 ||
        cvode_check(CVodeSetUserData(m->cvode, m), "CVodeSetUserData", err) < 0 ||
        cvode_check(CVodeSVtolerances(m->cvode, m->p.rtol, atol), "CVodeSVtolerances", err) < 0)
        return -1;
    m->jac_mat = SUNDenseMatrix(m->n, m->n, m->sunctx);
    if (!m->jac_mat)
        return ives_err_set(err, "plant: SUNDenseMatrix failed");
    m->ls = SUNLinSol_Dense(m->y, m->jac_mat, m->sunctx);
    if (!m->ls)
        return ives_err_set(err, "plant: SUNLinSol_Dense failed");
    if (cvode_check(CVodeSetLinearSolver(m->cvode, m->ls, m->jac_mat), "CVodeSetLinearSolver", err) < 0 ||
        cvode_check(CVodeSetJacFn(m->cvode, plant_jac), "CVodeSetJacFn", err) < 0 ||
        cvode_check(CVodeSetMaxNumSteps(m->cvode, 100000), "CVodeSetMaxNumSteps", err) < 0)
        return -1;
    return 0;
}

/* ARKODE's explicit Runge-Kutta, Zonneveld's 5-stage order-4 pair (ARKODE's
 * own default of order 4), on the same tolerances. */
static int plant_erk_create(struct plant_model *m, double t0, N_Vector atol, struct ives_err *err)
{
    m->erk = ERKStepCreate(plant_rhs, t0, m->y, m->sunctx);
    if (!m->erk)
        return ives_err_set(err, "plant: ERKStepCreate failed");
#if SUNDIALS_VERSION_MAJOR < 7
    if (ark_check(ERKStepSetErrHandlerFn(m->erk, plant_quiet_errors, NULL), "ERKStepSetErrHandlerFn", err) < 0)
        return -1;
#endif
    if (ark_check(ERKStepSetTableNum(m->erk, ARKODE_ZONNEVELD_5_3_4), "ERKStepSetTableNum", err) < 0 ||
        ark_check(PLANT_ARK(SetUserData)(m->erk, m), "SetUserData", err) < 0 ||
        ark_check(PLANT_ARK(SVtolerances)(m->erk, m->p.rtol, atol), "SVtolerances", err) < 0 ||
        ark_check(PLANT_ARK(SetMaxNumSteps)(m->erk, 100000), "SetMaxNumSteps", err) < 0 ||
        ark_check(PLANT_ARK(SetMaxErrTestFails)(m->erk, 20), "SetMaxErrTestFails", err) < 0)
        return -1;
    m->erk_stale = true;
    return 0;
}

int plant_model_create(struct plant_model **out, enum plant_structure s,
                       const struct plant_params *p, const struct wheel_params *w,
                       bool uemf, double air_gap_m, double static_load_n,
                       double v0_mps, int64_t t0_ns, struct ives_err *err)
{
    *out = NULL;
    if (plant_validate(p, w, s, err) < 0)
        return -1;
    if (!ives_finite(v0_mps))
        return ives_err_set(err, "plant: initial speed %g m/s is not finite", v0_mps);
    if (!ives_finite(static_load_n) || !(static_load_n > 0.0))
        return ives_err_set(err, "plant: static tyre load %g N must be finite and positive", static_load_n);
    if (!ives_finite(air_gap_m) || !(air_gap_m > 0.0))
        return ives_err_set(err, "srm.air_gap_m = %g m: must be finite and positive", air_gap_m);

    struct plant_model *m = calloc(1, sizeof *m);
    if (!m)
        return ives_err_set(err, "plant: out of memory");
    m->structure = s;
    m->cmd_t_ns = INT64_MIN;
    m->p = *p;
    m->w = *w;
    m->uemf = uemf;
    m->air_gap_m = air_gap_m;
    m->static_load_n = static_load_n;
    m->ndof = plant_dof(s);
    m->n = 2 * m->ndof + PLANT_NEXTRA;
    m->t_ns = t0_ns;
    m->u_max_n = INFINITY;
    m->sunctx = NULL;
    m->y = NULL;
    m->jac_mat = NULL;
    m->ls = NULL;
    m->cvode = NULL;

    {
        const int n = m->ndof;
        double mass[PLANT_MAX_DOF * PLANT_MAX_DOF], k[PLANT_MAX_DOF * PLANT_MAX_DOF],
            c[PLANT_MAX_DOF * PLANT_MAX_DOF];
        plant_linear_matrices(s, p, mass, k, c);
        for (int i = 0; i < n; i++) {
            m->mass[i] = mass[i * n + i];
            for (int j = 0; j < n; j++) {
                m->minv_k[i * n + j] = k[i * n + j] / m->mass[i];
                m->minv_c[i * n + j] = c[i * n + j] / m->mass[i];
            }
        }
    }

    int flag;
#if SUNDIALS_VERSION_MAJOR >= 7
    flag = SUNContext_Create(SUN_COMM_NULL, &m->sunctx);
#else
    flag = SUNContext_Create(NULL, &m->sunctx);
#endif
    if (flag != 0) {
        ives_err_set(err, "plant: SUNContext_Create failed (%d)", flag);
        goto out_free_model;
    }
    m->y = N_VNew_Serial(m->n, m->sunctx);
    if (!m->y) {
        ives_err_set(err, "plant: N_VNew_Serial failed");
        goto out_free_context;
    }
    double *y = N_VGetArrayPointer(m->y);
    memset(y, 0, sizeof(double) * (size_t)m->n);
    y[PLANT_OMEGA(m->ndof)] = v0_mps / w->r_t;  /* rolling without slip */
    y[PLANT_V(m->ndof)] = v0_mps;

    double t0 = (double)t0_ns * 1e-9;
    N_Vector atol = N_VClone(m->y);
    if (!atol) {
        ives_err_set(err, "plant: N_VClone failed");
        goto out_free_vector;
    }
    {
        double *a = N_VGetArrayPointer(atol);
        for (int j = 0; j < m->ndof; j++) {
            a[PLANT_Z(j)] = p->atol_m;
            a[PLANT_ZDOT(m->ndof, j)] = 100.0 * p->atol_m;
        }
        a[PLANT_OMEGA(m->ndof)] = 100.0 * p->atol_m / w->r_t;
        a[PLANT_V(m->ndof)] = 100.0 * p->atol_m;
        a[PLANT_X(m->ndof)] = 100.0 * p->atol_m;
    }
    /* Failures reach the user through err, with the time and the call that
     * failed; SUNDIALS' own printing to stderr would only duplicate them. */
#if SUNDIALS_VERSION_MAJOR >= 7
    SUNContext_ClearErrHandlers(m->sunctx);
#endif
    flag = p->integrator == PLANT_INTEGRATOR_ERK ? plant_erk_create(m, t0, atol, err)
                                                 : plant_bdf_create(m, t0, atol, err);
    N_VDestroy(atol);
    if (flag < 0)
        goto out_free_integrator;
    *out = m;
    return 0;

out_free_integrator:
    PLANT_ARK(Free)(&m->erk);
    CVodeFree(&m->cvode);
    SUNLinSolFree(m->ls);
    SUNMatDestroy(m->jac_mat);
out_free_vector:
    N_VDestroy(m->y);
out_free_context:
    SUNContext_Free(&m->sunctx);
out_free_model:
    free(m);
    return -1;
}

void plant_model_free(struct plant_model *m)
{
    if (!m)
        return;
    PLANT_ARK(Free)(&m->erk);
    CVodeFree(&m->cvode);
    SUNLinSolFree(m->ls);
    SUNMatDestroy(m->jac_mat);
    N_VDestroy(m->y);
    SUNContext_Free(&m->sunctx);
    free(m);
}

int plant_model_set_vertical(struct plant_model *m, const double *z, const double *zdot,
                             struct ives_err *err)
{
    double *y = N_VGetArrayPointer(m->y);
    for (int j = 0; j < m->ndof; j++) {
        if (!ives_finite(z[j]) || !ives_finite(zdot[j]))
            return ives_err_set(err, "plant: initial state of DOF %s is not finite",
                                plant_dof_name(m->structure, j));
        y[PLANT_Z(j)] = z[j];
        y[PLANT_ZDOT(m->ndof, j)] = zdot[j];
    }
    m->erk_stale = true;
    return 0;
}

static void plant_fill_record(struct plant_model *m, double t, const double *y,
                              const struct plant_forces *f, struct ives_plant_record *rec)
{
    double yd[PLANT_NMAX];
    const int n = m->ndof;
    plant_derivatives(m, y, f, yd);
    const int ir = rotor_dof(m->structure), is = stator_dof(m->structure);
    rec->t_s = t;
    rec->sma = yd[PLANT_ZDOT(n, PS_S)]; /* zdd_s, body acceleration (PS_S = DV_S = 0) */
    if (m->structure == PLANT_PASSIVE) {
        rec->rs = y[PLANT_Z(PS_S)] - y[PLANT_Z(PS_AMS)];
        rec->td = y[PLANT_Z(PS_MR)] - y[PLANT_Z(PS_T)];
    } else {
        rec->rs = y[PLANT_Z(DV_S)] - y[PLANT_Z(DV_AX)];
        rec->td = y[PLANT_Z(DV_AX)] - y[PLANT_Z(DV_T)];
    }
    rec->ecc = y[PLANT_Z(is)] - y[PLANT_Z(ir)];
    rec->u_n = m->structure == PLANT_ASS_DVAS ? m->u_n : 0.0;
    rec->ftz_n = f->ftz_n;
    rec->fu_n = f->fu_n;
    rec->fx_n = f->fx_n;
    rec->torque_nm = f->torque_nm;
    rec->omega_radps = y[PLANT_OMEGA(n)];
    rec->v_mps = y[PLANT_V(n)];
    rec->zr_m = f->zr_m;
}

/* Inputs may come from another process (the lab): refuse NaN and Inf here too. */
static int plant_check_blocks(const struct ives_srm_block *srm, const struct ives_tire_block *tire,
                              struct ives_err *err)
{
    if (tire) {
        if (tire->count < 1 || tire->count > IVES_BLOCK_MAX || !(tire->dt_s > 0.0))
            return ives_err_set(err, "plant: tyre block has %d samples at %g s", tire->count, tire->dt_s);
        for (int j = 0; j < tire->count; j++)
            if (!ives_finite(tire->fz_n[j]) || !ives_finite(tire->dfz_dz[j]) ||
                !ives_finite(tire->dfz_dzdot[j]) || !ives_finite(tire->z_ref_m[j]) ||
                !ives_finite(tire->zdot_ref_mps[j]) || !ives_finite(tire->zr_m[j]))
                return ives_err_set(err, "plant: tyre block sample %d is not finite", j);
        if (!ives_finite(tire->mu_x) || !ives_finite(tire->dmu_domega) || !ives_finite(tire->dmu_dv) ||
            !ives_finite(tire->omega_ref) || !ives_finite(tire->v_ref))
            return ives_err_set(err, "plant: tyre block longitudinal coefficients are not finite");
    }
    if (srm) {
        if (srm->count < 1 || srm->count > IVES_BLOCK_MAX || !(srm->dt_s > 0.0))
            return ives_err_set(err, "plant: SRM block has %d samples at %g s", srm->count, srm->dt_s);
        for (int j = 0; j < srm->count; j++) {
            if (!ives_finite(srm->torque_nm[j]))
                return ives_err_set(err, "plant: SRM block torque sample %d is not finite", j);
            for (int k = 0; k < IVES_NPHASE; k++)
                if (!ives_finite(srm->radial_nm[j][k]))
                    return ives_err_set(err, "plant: SRM block radial sample %d of phase %d is not finite", j, k);
        }
    }
    return 0;
}

int plant_step(struct plant_model *m, const struct ives_srm_block *srm,
               const struct ives_tire_block *tire, const struct ives_control *ctrl,
               int64_t t_to_ns, double record_dt_s, plant_record_fn record, void *user,
               struct ives_err *err)
{
    if (t_to_ns <= m->t_ns)
        return ives_err_set(err, "plant: step to %lld ns is not after the current time %lld ns",
                            (long long)t_to_ns, (long long)m->t_ns);
    double t_from = (double)m->t_ns * 1e-9, t_to = (double)t_to_ns * 1e-9;
    if (tire && !m->hold_inputs) {
        double t0 = (double)tire->t_ns * 1e-9;
        double t1 = t0 + tire->dt_s * (tire->count - 1);
        if (t0 > t_from + 1e-12 || t1 < t_to - 1e-12)
            return ives_err_set(err, "plant: tyre block [%.6f, %.6f] s does not cover the step [%.6f, %.6f] s",
                                t0, t1, t_from, t_to);
    }
    if (srm && !m->hold_inputs) {
        double t0 = (double)srm->t_ns * 1e-9;
        double t1 = t0 + srm->dt_s * (srm->count - 1);
        if (t0 > t_from + 1e-12 || t1 < t_to - 1e-12)
            return ives_err_set(err, "plant: SRM block [%.6f, %.6f] s does not cover the step [%.6f, %.6f] s",
                                t0, t1, t_from, t_to);
    }
    double u = ctrl ? ctrl->u_n : 0.0;
    if (!ives_finite(u))
        return ives_err_set(err, "plant: control force is not finite");
    /* an actuator cannot exceed its limit, whoever sent the command */
    bool clamp = fabs(u) > m->u_max_n;
    if (clamp)
        u = copysign(m->u_max_n, u);
    if (ctrl && m->structure == PLANT_ASS_DVAS && ctrl->t_ns != m->cmd_t_ns) {
        m->cmd_t_ns = ctrl->t_ns;
        m->applied++;
        if (clamp)
            m->clamped++;
    }
    if (record && !(ives_finite(record_dt_s) && record_dt_s > 0.0))
        return ives_err_set(err, "plant: record interval %g s must be finite and positive", record_dt_s);
    if (plant_check_blocks(srm, tire, err) < 0)
        return -1;
    m->srm = srm;
    m->tire = tire;
    m->u_n = u;
    m->rhs_failed = false;

    int rc = -1;
    if (m->cvode) {
        /* Every exchange point may bring a jump in an input: restart the
         * multistep history there, with the last step size as a first guess. */
        if (cvode_check(CVodeReInit(m->cvode, t_from, m->y), "CVodeReInit", err) < 0 ||
            cvode_check(CVodeSetStopTime(m->cvode, t_to), "CVodeSetStopTime", err) < 0)
            goto out_clear_inputs;
        if (m->h_last > 0.0 &&
            cvode_check(CVodeSetInitStep(m->cvode, fmin(m->h_last, t_to - t_from)), "CVodeSetInitStep", err) < 0)
            goto out_clear_inputs;
    } else if (m->erk_stale) {
        /* A one-step method keeps no history to restart: it needs a reset
         * only when its state is not the plant's (new, or set from outside). */
        if (ark_check(PLANT_ARK(Reset)(m->erk, t_from, m->y), "Reset", err) < 0)
            goto out_clear_inputs;
        m->erk_stale = false;
    }
    long erk_steps0 = 0;
    if (m->erk)
        PLANT_ARK(GetNumSteps)(m->erk, &erk_steps0);

    /* The records are taken on the run.substep_us grid, which is also where
     * the blocks' samples are, and so where their linear interpolation has
     * its kinks: the ERK stops at each exactly, so that none falls inside a
     * step (CVODE passes them, and interpolates to the record times). */
    int64_t rec_dt_ns = record ? (int64_t)llround(record_dt_s * 1e9) : 0;
    int64_t next_rec = rec_dt_ns > 0 ? (m->t_ns / rec_dt_ns + 1) * rec_dt_ns : t_to_ns + 1;
    for (;;) {
        int64_t target_ns = next_rec <= t_to_ns ? next_rec : t_to_ns;
        double tout = (double)target_ns * 1e-9, tret = t_from;
        int flag;
        if (m->cvode)
            flag = CVode(m->cvode, tout, m->y, &tret, CV_NORMAL);
        else if ((flag = PLANT_ARK(SetStopTime)(m->erk, tout)) >= 0)
            flag = PLANT_ARK(Evolve)(m->erk, tout, m->y, &tret, ARK_NORMAL);
        if (flag < 0) {
            if (m->rhs_failed)
                ives_err_set(err, "plant: at t = %.6f s: %s", tret, m->rhs_err.msg);
            else if (m->cvode)
                cvode_check(flag, "CVode", err);
            else
                ark_check(flag, "Evolve", err);
            m->erk_stale = true;
            goto out_clear_inputs;
        }
        const double *y = N_VGetArrayPointer(m->y);
        for (int j = 0; j < m->n; j++) {
            if (!ives_finite(y[j])) {
                ives_err_set(err, "plant: state %d is not finite at t = %.6f s", j, tout);
                goto out_clear_inputs;
            }
        }
        if (target_ns == next_rec) {
            struct plant_forces f;
            struct ives_plant_record rec;
            if (plant_coupling(m, tout, y, &f, err) < 0)
                goto out_clear_inputs;
            plant_fill_record(m, tout, y, &f, &rec);
            if (record(user, &rec) < 0) {
                ives_err_set(err, "plant: recording the sample at t = %.6f s failed", tout);
                goto out_clear_inputs;
            }
            next_rec += rec_dt_ns;
        }
        if (target_ns == t_to_ns)
            break;
    }
    if (m->cvode) {
        sunrealtype h = 0.0;
        long ns = 0, nj = 0;
        if (CVodeGetLastStep(m->cvode, &h) == CV_SUCCESS && h > 0.0)
            m->h_last = h;
        CVodeGetNumSteps(m->cvode, &ns);
        CVodeGetNumJacEvals(m->cvode, &nj);
        m->n_steps += ns;
        m->n_jac += nj;
    } else {
        long ns = 0;
        PLANT_ARK(GetNumSteps)(m->erk, &ns);
        m->n_steps += ns - erk_steps0;
    }
    m->t_ns = t_to_ns;
    rc = 0;

out_clear_inputs:
    m->srm = NULL;
    m->tire = NULL;
    return rc;
}

int64_t plant_output_time(const struct plant_model *m)
{
    return m->t_ns;
}

void plant_model_hold_inputs(struct plant_model *m, bool hold)
{
    m->hold_inputs = hold;
}

void plant_model_limit_control(struct plant_model *m, double u_max_n)
{
    m->u_max_n = u_max_n;
}

void plant_actuation(const struct plant_model *m, struct ives_actuation *out)
{
    *out = (struct ives_actuation){.applied = m->applied, .clamped = m->clamped, .outages = 0,
                                   .outage_start_ns = -1, .outage_end_ns = -1, .passive_ns = 0};
}

void plant_output(const struct plant_model *m, struct ives_plant_state *out)
{
    const double *y = N_VGetArrayPointer(m->y);
    const int n = m->ndof;
    const int it = plant_tire_dof(m->structure);
    memset(out, 0, sizeof *out);
    out->t_ns = m->t_ns;
    out->omega_radps = y[PLANT_OMEGA(n)];
    out->v_mps = y[PLANT_V(n)];
    out->x_m = y[PLANT_X(n)];
    out->z_t_m = y[PLANT_Z(it)];
    out->zdot_t_mps = y[PLANT_ZDOT(n, it)];
    out->ecc_m = y[PLANT_Z(stator_dof(m->structure))] - y[PLANT_Z(rotor_dof(m->structure))];
    if (m->structure != PLANT_PASSIVE) {
        const double *z = &y[PLANT_Z(0)], *zd = &y[PLANT_ZDOT(n, 0)];
        out->x22[0] = zd[DV_S];
        out->x22[1] = zd[DV_MR];
        out->x22[2] = zd[DV_MS];
        out->x22[3] = zd[DV_AX];
        out->x22[4] = zd[DV_T];
        out->x22[5] = z[DV_AX] - z[DV_S];
        out->x22[6] = z[DV_MS] - z[DV_MR];
        out->x22[7] = z[DV_AX] - z[DV_MS];
        out->x22[8] = z[DV_AX] - z[DV_T];
    }
    plant_actuation(m, &out->act);
}

void plant_vertical_state(const struct plant_model *m, double *z, double *zdot)
{
    const double *y = N_VGetArrayPointer(m->y);
    for (int j = 0; j < m->ndof; j++) {
        z[j] = y[PLANT_Z(j)];
        zdot[j] = y[PLANT_ZDOT(m->ndof, j)];
    }
}

void plant_stats(const struct plant_model *m, long *steps, long *rhs_evals, long *jac_evals)
{
    *steps = m->n_steps;
    *rhs_evals = m->n_rhs;
    *jac_evals = m->n_jac;
}
