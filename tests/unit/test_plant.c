/*
 * test_plant: physics checks of the quarter-car structures (eqs. 19-21) as
 * integrated by each of the plant's integrators in turn (plant.integrator:
 * ARKODE's explicit Runge-Kutta, CVODE's BDF): rest with zero input, undamped natural frequencies
 * against the eigenfrequencies of (M, K) from LAPACKE, the UEMF as a negative
 * stiffness, decay of free vibration, the eq. 23 matrices against the
 * right-hand side, and the actuator limit (clamp and counts).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "ives_scenario.h"
#include "ives_test.h"
#include "plant_model.h"
#include "srm_model.h"

#define NDOF_MAX PLANT_MAX_DOF
#define K_CONTACT 1.5e5   /* N/m, a linear tyre-road contact for the modal tests */

/* The integrator every check runs under: main() runs them all under each. */
static int test_integrator = PLANT_INTEGRATOR_ERK;

/* The scenario defaults (Table 1), with tighter tolerances for the modal checks. */
static struct plant_params default_plant(void)
{
    struct plant_params p = ives_test_defaults()->plant;
    p.integrator = test_integrator;
    p.rtol = 1e-9;
    p.atol_m = 1e-13;
    return p;
}

/* No rolling resistance, so the wheel states stay out of the vertical checks. */
static struct wheel_params default_wheel(void)
{
    struct wheel_params w = ives_test_defaults()->wheel;
    w.mu_rr = 0.0;
    return w;
}

/* Static load of a structure with the plant parameters p. */
static double static_load(enum plant_structure s, const struct plant_params *p)
{
    struct ives_scenario sc = *ives_test_defaults();
    sc.plant = *p;
    return ives_static_load(&sc, s);
}

/* A plant of structure s at its static load, the SRM's 0.8 mm air gap and
 * speed v0, from t = 0; NULL after a failed check. */
static struct plant_model *test_plant_create(enum plant_structure s, const struct plant_params *p,
                                             const struct wheel_params *w, bool uemf, double v0)
{
    struct ives_err err;
    struct plant_model *m = NULL;
    CHECK(plant_model_create(&m, s, p, w, uemf, 0.8e-3, static_load(s, p), v0, 0, &err) == 0,
          "plant_model_create: %s", err.msg);
    return m;
}

/* A tyre block of a linear contact spring k_c about equilibrium, for [t0, t0 + span]. */
static void linear_tire_block(struct ives_tire_block *b, int64_t t0_ns, double span_s, double load,
                              double k_c)
{
    memset(b, 0, sizeof *b);
    b->t_ns = t0_ns;
    b->dt_s = span_s;
    b->count = 2;
    for (int j = 0; j < 2; j++) {
        b->fz_n[j] = load;
        b->dfz_dz[j] = -k_c;
    }
}

/* A constant SRM block (no torque) with the given radial numerators. */
static void constant_srm_block(struct ives_srm_block *b, int64_t t0_ns, double span_s,
                               const double radial[IVES_NPHASE])
{
    memset(b, 0, sizeof *b);
    b->t_ns = t0_ns;
    b->dt_s = span_s;
    b->count = 2;
    for (int j = 0; j < 2; j++)
        for (int k = 0; k < IVES_NPHASE; k++)
            b->radial_nm[j][k] = radial[k];
}

struct trace {
    double *t, *q;
    size_t n, cap;
    const double *weights; /* modal projection phi^T M */
    struct plant_model *m;
    int ndof;
};

static int trace_record(void *user, const struct ives_plant_record *rec)
{
    struct trace *tr = user;
    double z[NDOF_MAX], zd[NDOF_MAX];
    plant_vertical_state(tr->m, z, zd);
    if (tr->n == tr->cap)
        return -1;
    double q = 0.0;
    for (int j = 0; j < tr->ndof; j++)
        q += tr->weights[j] * z[j];
    tr->t[tr->n] = rec->t_s;
    tr->q[tr->n] = q;
    tr->n++;
    return 0;
}

/* Frequency from the zero crossings of q(t), Hz. */
static double crossing_frequency(const struct trace *tr)
{
    double first = -1.0, last = -1.0;
    int crossings = 0;
    for (size_t i = 1; i < tr->n; i++) {
        if ((tr->q[i - 1] < 0.0) != (tr->q[i] < 0.0)) {
            double f = tr->q[i - 1] / (tr->q[i - 1] - tr->q[i]);
            double tc = tr->t[i - 1] + f * (tr->t[i] - tr->t[i - 1]);
            if (first < 0.0)
                first = tc;
            last = tc;
            crossings++;
        }
    }
    if (crossings < 3)
        return -1.0;
    return (crossings - 1) / (2.0 * (last - first));
}

/* Generalised symmetric eigenproblem K phi = w^2 M phi; phi columns M-orthonormal. */
static int modes(int n, const double *mass, const double *stiff, double *w2, double *phi)
{
    double b[NDOF_MAX * NDOF_MAX];
    memcpy(phi, stiff, sizeof(double) * (size_t)(n * n));
    memcpy(b, mass, sizeof(double) * (size_t)(n * n));
    return LAPACKE_dsygv(LAPACK_ROW_MAJOR, 1, 'V', 'U', n, phi, n, b, n, w2);
}

/* Simulates a free vibration along mode `mode` and returns its frequency. */
static double simulate_mode(enum plant_structure s, const struct plant_params *p, const double *phi,
                            const double *mass, int mode, double f_expected, bool uemf,
                            const double radial[IVES_NPHASE])
{
    const int n = plant_dof(s);
    struct wheel_params w = default_wheel();
    struct ives_err err;
    double load = static_load(s, p);
    struct plant_model *m = test_plant_create(s, p, &w, uemf, 40.0);
    if (!m)
        return -1.0;
    double z[NDOF_MAX], zd[NDOF_MAX] = {0};
    double scale = 0.0;
    for (int j = 0; j < n; j++)
        scale = fmax(scale, fabs(phi[j * n + mode]));
    for (int j = 0; j < n; j++)
        z[j] = 1e-5 * phi[j * n + mode] / scale;  /* 10 um, small amplitude */
    plant_model_set_vertical(m, z, zd, &err);

    double weights[NDOF_MAX];
    for (int j = 0; j < n; j++)
        weights[j] = phi[j * n + mode] * mass[j * n + j];

    double periods = 30.0;
    double duration = periods / f_expected;
    double rec_dt = 1.0 / (f_expected * 200.0);
    int64_t step_ns = 1000000;  /* 1 ms exchange steps */
    size_t cap = (size_t)(duration / rec_dt) + 1000;
    struct trace tr = {.t = malloc(cap * sizeof(double)), .q = malloc(cap * sizeof(double)),
                       .cap = cap, .weights = weights, .m = m, .ndof = n};
    int64_t end_ns = (int64_t)ceil(duration * 1e3) * step_ns;
    for (int64_t t = 0; t < end_ns; t += step_ns) {
        struct ives_tire_block tb;
        struct ives_srm_block sb;
        linear_tire_block(&tb, t, step_ns * 1e-9, load, K_CONTACT);
        constant_srm_block(&sb, t, step_ns * 1e-9, radial);
        if (plant_step(m, &sb, &tb, NULL, t + step_ns, rec_dt, trace_record, &tr, &err) < 0) {
            CHECK(0, "plant_step: %s", err.msg);
            break;
        }
    }
    double f = crossing_frequency(&tr);
    free(tr.t);
    free(tr.q);
    plant_model_free(m);
    return f;
}

static void test_natural_frequencies(enum plant_structure s)
{
    struct plant_params p = default_plant();
    p.c_s = p.c_d = p.c_t = 0.0;
    const int n = plant_dof(s);
    double mass[NDOF_MAX * NDOF_MAX], stiff[NDOF_MAX * NDOF_MAX], damp[NDOF_MAX * NDOF_MAX];
    plant_linear_matrices(s, &p, mass, stiff, damp);
    stiff[plant_tire_dof(s) * n + plant_tire_dof(s)] += K_CONTACT;
    double w2[NDOF_MAX], phi[NDOF_MAX * NDOF_MAX];
    CHECK(modes(n, mass, stiff, w2, phi) == 0, "dsygv failed");
    double radial[IVES_NPHASE] = {0, 0, 0, 0};
    for (int i = 0; i < n; i++) {
        double f_eig = sqrt(w2[i]) / (2.0 * M_PI);
        double f_sim = simulate_mode(s, &p, phi, mass, i, f_eig, false, radial);
        double big = 0.0;
        for (int j = 0; j < n; j++)
            big = fmax(big, fabs(phi[j * n + i]));
        printf("  %-8s mode %d: eigen %.4f Hz, simulated %.4f Hz, shape", ives_structure_name(s), i, f_eig,
               f_sim);
        for (int j = 0; j < n; j++)
            printf(" %s %+.3f", plant_dof_name(s, j), phi[j * n + i] / big);
        printf("\n");
        CHECK(fabs(f_sim - f_eig) <= 0.01 * f_eig, "structure %d mode %d: %.5f Hz vs %.5f Hz",
              (int)s, i, f_sim, f_eig);
    }
}

/* With constant radial numerators, eq. 9 adds a negative stiffness k_u between
 * rotor and stator: the eccentricity mode must drop to the eigenfrequency of
 * K with k_b - k_u. */
static void test_uemf_negative_stiffness(void)
{
    enum plant_structure s = PLANT_DVAS;
    struct plant_params p = default_plant();
    p.c_s = p.c_d = p.c_t = 0.0;
    const int n = plant_dof(s);
    double radial[IVES_NPHASE] = {2.0, 1.0, 0.5, 1.5}; /* N*m*rad */
    const double lg = 0.8e-3;
    double ku = 0.0;
    for (int k = 0; k < IVES_NPHASE; k++)
        ku += 2.0 * radial[k] * pow(cos(srm_beta(k)), 2) / (lg * lg);
    double fu, dfu;
    struct ives_err err;
    CHECK(ives_uemf_vertical(radial, 0.0, lg, &fu, &dfu, &err) == 0, "uemf: %s", err.msg);
    CHECK_NEAR(dfu, -ku, 1e-9 * ku, "dF_u/d eps at 0 equals -k_u");

    double mass[NDOF_MAX * NDOF_MAX], stiff[NDOF_MAX * NDOF_MAX], damp[NDOF_MAX * NDOF_MAX];
    struct plant_params pu = p;
    pu.k_b = p.k_b - ku;
    plant_linear_matrices(s, &pu, mass, stiff, damp);
    stiff[plant_tire_dof(s) * n + plant_tire_dof(s)] += K_CONTACT;
    double w2[NDOF_MAX], phi[NDOF_MAX * NDOF_MAX];
    CHECK(modes(n, mass, stiff, w2, phi) == 0, "dsygv failed");
    int top = n - 1; /* the rotor-stator mode is the highest */
    double f_eig = sqrt(w2[top]) / (2.0 * M_PI);
    double f_sim = simulate_mode(s, &p, phi, mass, top, f_eig, true, radial);
    double f_plain = 0.0;
    {
        double st2[NDOF_MAX * NDOF_MAX], w2b[NDOF_MAX], phib[NDOF_MAX * NDOF_MAX];
        plant_linear_matrices(s, &p, mass, st2, damp);
        st2[plant_tire_dof(s) * n + plant_tire_dof(s)] += K_CONTACT;
        modes(n, mass, st2, w2b, phib);
        f_plain = sqrt(w2b[top]) / (2.0 * M_PI);
    }
    printf("  UEMF k_u = %.4g N/m: ECC mode %.3f Hz without, %.3f Hz expected with, %.3f Hz simulated\n",
           ku, f_plain, f_eig, f_sim);
    CHECK(fabs(f_sim - f_eig) <= 0.01 * f_eig, "UEMF mode %.4f vs %.4f Hz", f_sim, f_eig);
    CHECK(f_sim < f_plain, "the UEMF must lower the ECC mode (negative stiffness)");
}

struct energy_trace {
    struct plant_model *m;
    const double *mass, *stiff;
    int n;
    double e0, e_last, e_max_rise;
    int samples;
};

static double energy(const struct energy_trace *et)
{
    double z[NDOF_MAX], zd[NDOF_MAX];
    plant_vertical_state(et->m, z, zd);
    double e = 0.0;
    for (int i = 0; i < et->n; i++) {
        e += 0.5 * et->mass[i * et->n + i] * zd[i] * zd[i];
        for (int j = 0; j < et->n; j++)
            e += 0.5 * z[i] * et->stiff[i * et->n + j] * z[j];
    }
    return e;
}

static int energy_record(void *user, const struct ives_plant_record *rec)
{
    (void)rec;
    struct energy_trace *et = user;
    double e = energy(et);
    if (et->samples > 0 && e > et->e_last)
        et->e_max_rise = fmax(et->e_max_rise, (e - et->e_last) / et->e0);
    et->e_last = e;
    et->samples++;
    return 0;
}

static void test_rest_and_decay(enum plant_structure s)
{
    struct plant_params p = default_plant();
    struct wheel_params w = default_wheel();
    const int n = plant_dof(s);
    double load = static_load(s, &p);
    struct ives_err err;
    struct plant_model *m = test_plant_create(s, &p, &w, true, 40.0);
    if (!m)
        return;
    /* rest: zero input (contact at its static load, no UEMF numerators, no control) */
    double radial[IVES_NPHASE] = {0, 0, 0, 0};
    struct ives_control ctrl = {.t_ns = 0, .u_n = 0.0};
    for (int64_t t = 0; t < 500000000; t += 1000000) {
        struct ives_tire_block tb;
        struct ives_srm_block sb;
        linear_tire_block(&tb, t, 1e-3, load, K_CONTACT);
        constant_srm_block(&sb, t, 1e-3, radial);
        if (plant_step(m, &sb, &tb, &ctrl, t + 1000000, 0.0, NULL, NULL, &err) < 0) {
            CHECK(0, "plant_step: %s", err.msg);
            break;
        }
    }
    double z[NDOF_MAX], zd[NDOF_MAX], worst = 0.0;
    plant_vertical_state(m, z, zd);
    for (int j = 0; j < n; j++)
        worst = fmax(worst, fmax(fabs(z[j]), fabs(zd[j])));
    CHECK(worst == 0.0, "structure %d moved at rest: %g", (int)s, worst);
    plant_model_free(m);

    /* decay: lift the body 1 cm, release, energy (with the contact spring) falls */
    m = test_plant_create(s, &p, &w, false, 40.0);
    if (!m)
        return;
    double mass[NDOF_MAX * NDOF_MAX], stiff[NDOF_MAX * NDOF_MAX], damp[NDOF_MAX * NDOF_MAX];
    plant_linear_matrices(s, &p, mass, stiff, damp);
    stiff[plant_tire_dof(s) * n + plant_tire_dof(s)] += K_CONTACT;
    /* static deflection shape of a 1 cm body lift: solve K z = f with f on the body */
    double kz[NDOF_MAX * NDOF_MAX], f[NDOF_MAX] = {0};
    lapack_int ipiv[NDOF_MAX];
    memcpy(kz, stiff, sizeof kz);
    f[0] = 1.0;
    LAPACKE_dgesv(LAPACK_ROW_MAJOR, n, 1, kz, n, ipiv, f, 1);
    double zi[NDOF_MAX], zdi[NDOF_MAX] = {0};
    for (int j = 0; j < n; j++)
        zi[j] = 0.01 * f[j] / f[0];
    plant_model_set_vertical(m, zi, zdi, &err);
    struct energy_trace et = {.m = m, .mass = mass, .stiff = stiff, .n = n};
    et.e0 = energy(&et);
    et.e_last = et.e0;
    for (int64_t t = 0; t < 5000000000LL; t += 1000000) {
        struct ives_tire_block tb;
        linear_tire_block(&tb, t, 1e-3, load, K_CONTACT);
        if (plant_step(m, NULL, &tb, NULL, t + 1000000, 1e-3, energy_record, &et, &err) < 0) {
            CHECK(0, "plant_step: %s", err.msg);
            break;
        }
    }
    printf("  %-8s decay: energy %.4g J -> %.4g J after 5 s, largest rise between samples %.2g of E0\n",
           ives_structure_name(s), et.e0, et.e_last, et.e_max_rise);
    CHECK(et.e_last < 1e-3 * et.e0, "structure %d: energy did not decay (%g of E0)", (int)s, et.e_last / et.e0);
    CHECK(et.e_max_rise < 1e-6, "structure %d: energy rose by %g of E0 with only dampers", (int)s, et.e_max_rise);
    plant_model_free(m);
}

/* Eq. 23's A, B_w, B_u against the right-hand side of eq. 21. */
static void test_eq23_matches_rhs(void)
{
    enum plant_structure s = PLANT_ASS_DVAS;
    struct plant_params p = default_plant();
    struct wheel_params w = default_wheel();
    double a[81], bw[18], bu[9];
    plant_eq23_matrices(&p, a, bw, bu);
    double load = static_load(s, &p);
    const double z[5] = {1e-3, -2e-4, 3e-4, -5e-4, 2e-4}, zd[5] = {0.01, -0.03, 0.02, 0.04, -0.05};
    const double u = 120.0, dftz = 35.0;
    /* state of eq. 22 */
    double x[9] = {zd[0], zd[1], zd[2], zd[3], zd[4], z[3] - z[0], z[2] - z[1], z[3] - z[2], z[3] - z[4]};
    /* x' predicted by eq. 23 with w = [dF_tz, 0] */
    double xd[9];
    for (int i = 0; i < 9; i++) {
        xd[i] = bu[i] * u + bw[i * 2] * dftz;
        for (int j = 0; j < 9; j++)
            xd[i] += a[i * 9 + j] * x[j];
    }
    /* the plant integrated over a short step from that state, by finite difference */
    struct ives_err err;
    struct plant_model *m = test_plant_create(s, &p, &w, false, 40.0);
    if (!m)
        return;
    plant_model_set_vertical(m, z, zd, &err);
    struct ives_tire_block tb;
    linear_tire_block(&tb, 0, 1e-6, load + dftz, 0.0);
    struct ives_control ctrl = {.t_ns = 0, .u_n = u};
    const int64_t dt_ns = 100;  /* 0.1 us: forward difference error ~ 1e-4 */
    CHECK(plant_step(m, NULL, &tb, &ctrl, dt_ns, 0.0, NULL, NULL, &err) == 0, "step: %s", err.msg);
    double z1[5], zd1[5];
    plant_vertical_state(m, z1, zd1);
    double x1[9] = {zd1[0], zd1[1], zd1[2], zd1[3], zd1[4], z1[3] - z1[0], z1[2] - z1[1], z1[3] - z1[2],
                    z1[3] - z1[4]};
    for (int i = 0; i < 9; i++) {
        double fd = (x1[i] - x[i]) / (dt_ns * 1e-9);
        CHECK(fabs(fd - xd[i]) <= 1e-3 * fmax(1.0, fabs(xd[i])), "eq. 23 row %d: %.6g vs plant %.6g", i,
              xd[i], fd);
    }
    plant_model_free(m);
}

/* A tyre block at the static load with constant longitudinal coefficients. */
static void wheel_tire_block(struct ives_tire_block *b, int64_t t0_ns, double span_s, double load, double mu,
                             double dmu_domega, double dmu_dv, double omega_ref, double v_ref)
{
    linear_tire_block(b, t0_ns, span_s, load, 0.0);
    b->mu_x = mu;
    b->dmu_domega = dmu_domega;
    b->dmu_dv = dmu_dv;
    b->omega_ref = omega_ref;
    b->v_ref = v_ref;
}

/* Eq. 10 and the forward motion: (1) with no longitudinal force the wheel
 * spins up at exactly (T - mu R W)/I and the vehicle keeps its speed;
 * (2) whatever the slip force, I dw + R m dv = (T - mu R W) dt (F_x is
 * internal to wheel + vehicle); (3) with a stiff slip law wheel and vehicle
 * settle to one acceleration a = (T - M_r) / (I/R + m R). */
static void test_wheel_rotation(void)
{
    enum plant_structure s = PLANT_DVAS;
    struct plant_params p = default_plant();
    struct wheel_params w = ives_test_defaults()->wheel;
    double load = static_load(s, &p);
    const double torque = 30.0, v0 = 40.0, dt = 1e-3;
    double radial[IVES_NPHASE] = {0, 0, 0, 0};
    const double m_r = w.mu_rr * w.r_t * load;

    for (int variant = 0; variant < 3; variant++) {
        struct ives_err err;
        struct plant_model *m = test_plant_create(s, &p, &w, false, v0);
        if (!m)
            return;
        struct ives_plant_state st0, st;
        plant_output(m, &st0);
        double a_prev = 0.0, v_prev = st0.v_mps;
        for (int k = 0; k < 2000; k++) {
            int64_t t = (int64_t)k * 1000000;
            struct ives_tire_block tb;
            struct ives_srm_block sb;
            constant_srm_block(&sb, t, dt, radial);
            sb.torque_nm[0] = sb.torque_nm[1] = torque;
            if (variant == 0)
                wheel_tire_block(&tb, t, dt, load, 0.0, 0.0, 0.0, 0.0, 0.0);
            else if (variant == 1)
                wheel_tire_block(&tb, t, dt, load, 0.02, 0.004, -0.004 * w.r_t, v0 / w.r_t, v0);
            else {
                /* slip stiffness of B C D = 19 per unit slip, linearised at the current state */
                plant_output(m, &st);
                double kappa = (st.omega_radps * w.r_t - st.v_mps) / st.v_mps;
                double c = 19.0;
                wheel_tire_block(&tb, t, dt, load, c * kappa, c * w.r_t / st.v_mps,
                                 -c * st.omega_radps * w.r_t / (st.v_mps * st.v_mps), st.omega_radps, st.v_mps);
            }
            if (plant_step(m, &sb, &tb, NULL, t + 1000000, 0.0, NULL, NULL, &err) < 0) {
                CHECK(0, "plant_step: %s", err.msg);
                break;
            }
            plant_output(m, &st);
            a_prev = (st.v_mps - v_prev) / dt;
            v_prev = st.v_mps;
        }
        plant_output(m, &st);
        double t_end = 2.0;
        if (variant == 0) {
            CHECK_NEAR(st.omega_radps, st0.omega_radps + (torque - m_r) / w.i_t * t_end,
                       1e-6 * st0.omega_radps, "free wheel spins up at (T - M_r)/I");
            CHECK_NEAR(st.v_mps, v0, 1e-9, "no F_x: the vehicle keeps its speed");
        } else if (variant == 1) {
            double lhs = w.i_t * (st.omega_radps - st0.omega_radps) + w.r_t * w.m_quarter * (st.v_mps - v0);
            CHECK_NEAR(lhs, (torque - m_r) * t_end, 1e-6 * (torque - m_r) * t_end,
                       "I dw + R m dv = (T - M_r) dt whatever F_x");
        } else {
            double a = (torque - m_r) / (w.i_t / w.r_t + w.m_quarter * w.r_t);
            printf("  wheel: settled acceleration %.6f m/s^2, expected %.6f\n", a_prev, a);
            CHECK_NEAR(a_prev, a, 1e-3 * a, "wheel and vehicle settle to one acceleration");
            /* the slip that carries F_x = m a on the linear slip law F_x = c kappa F_z */
            double kappa = (st.omega_radps * w.r_t - st.v_mps) / st.v_mps;
            double kappa_expected = w.m_quarter * a / (19.0 * load);
            CHECK_NEAR(kappa, kappa_expected, 1e-2 * kappa_expected, "settled slip carries m a");
        }
        plant_model_free(m);
    }
}

static int last_u_record(void *user, const struct ives_plant_record *rec)
{
    *(double *)user = rec->u_n;
    return 0;
}

/* The actuator limit at the plant: a command beyond +-u_max is applied at
 * the limit and counted as clamped; each command sample (its stamp) counts
 * once however many steps hold it; without a command nothing is applied. */
static void test_actuator_limit(void)
{
    enum plant_structure s = PLANT_ASS_DVAS;
    struct plant_params p = default_plant();
    struct wheel_params w = default_wheel();
    double load = static_load(s, &p);
    struct ives_err err;
    struct plant_model *m = test_plant_create(s, &p, &w, false, 40.0);
    if (!m)
        return;
    plant_model_limit_control(m, 2500.0);
    /* stamp, force, then the force applied and the counts after the step */
    const struct { int64_t t_ns; double u, applied_u; uint64_t applied, clamped; bool none; } steps[] = {
        {0, 5000.0, 2500.0, 1, 1, false},       /* beyond the limit: clamped */
        {0, 5000.0, 2500.0, 1, 1, false},       /* the same sample held: not counted again */
        {2000000, -1e6, -2500.0, 2, 2, false},  /* below -u_max */
        {3000000, 2500.0, 2500.0, 3, 2, false}, /* at the limit: not clamped */
        {4000000, -300.0, -300.0, 4, 2, false},
        {0, 0.0, 0.0, 4, 2, true},              /* no command (passive): none applied */
    };
    for (size_t i = 0; i < sizeof steps / sizeof steps[0]; i++) {
        int64_t t = (int64_t)i * 1000000;
        struct ives_tire_block tb;
        linear_tire_block(&tb, t, 1e-3, load, K_CONTACT);
        struct ives_control ctrl = {.t_ns = steps[i].t_ns, .u_n = steps[i].u};
        double u_rec = NAN;
        if (plant_step(m, NULL, &tb, steps[i].none ? NULL : &ctrl, t + 1000000, 1e-3, last_u_record, &u_rec, &err) < 0) {
            CHECK(0, "plant_step %zu: %s", i, err.msg);
            break;
        }
        struct ives_actuation a;
        plant_actuation(m, &a);
        CHECK(u_rec == steps[i].applied_u, "step %zu: u %g applied as %g, expected %g", i, steps[i].u, u_rec,
              steps[i].applied_u);
        CHECK(a.applied == steps[i].applied && a.clamped == steps[i].clamped,
              "step %zu: %llu applied, %llu clamped; expected %llu, %llu", i, (unsigned long long)a.applied,
              (unsigned long long)a.clamped, (unsigned long long)steps[i].applied,
              (unsigned long long)steps[i].clamped);
        CHECK(a.outages == 0 && a.outage_start_ns == -1 && a.outage_end_ns == -1 && a.passive_ns == 0,
              "step %zu: the model reports outages", i);
    }
    plant_model_free(m);
}

int main(void)
{
    const int integrators[] = {PLANT_INTEGRATOR_ERK, PLANT_INTEGRATOR_BDF};
    for (size_t i = 0; i < sizeof integrators / sizeof integrators[0]; i++) {
        test_integrator = integrators[i];
        test_natural_frequencies(PLANT_PASSIVE);
        test_natural_frequencies(PLANT_DVAS);
        test_uemf_negative_stiffness();
        test_rest_and_decay(PLANT_PASSIVE);
        test_rest_and_decay(PLANT_DVAS);
        test_rest_and_decay(PLANT_ASS_DVAS);
        test_eq23_matches_rhs();
        test_wheel_rotation();
        test_actuator_limit();
    }
    return ives_test_finish("plant");
}
