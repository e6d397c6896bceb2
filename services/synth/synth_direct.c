/*
 * synth_direct: the direct design with the exact delay (synth_direct.h).
 * The closed loop at each frequency is one complex 10 x 10 solve (LAPACKE
 * zgesv) of (s I - A - B_u D(s) K) x = B_w,road; its RMS values are the
 * integral over the road band (log grid, trapezoids in f) of |.|^2 times the
 * road velocity's PSD. The optimiser is NLopt's COBYLA, deterministic, from
 * each start in turn. Units: s, Hz, m/s^2, m, N.
 */
#include "synth_direct.h"

#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>
#include <nlopt.h>

#include "ives_wk.h"
#include "loop_analysis.h"
#include "road_model.h"
#include "sim_runner.h"

#define DIRECT_F_MIN_HZ 1e-3      /* the margin's search band, as ives-synth --check */
#define DIRECT_F_MAX_HZ 5e3
#define DIRECT_MAXEVAL 1500       /* COBYLA evaluations per start */

int synth_direct_params_init(struct synth_direct_params *p, const struct synth_design *d,
                             const struct ives_scenario *s, double tau_d_s, int objective, struct ives_err *err)
{
    memset(p, 0, sizeof *p);
    p->tau_d_s = tau_d_s;
    p->period_s = s->controller.period_steps * s->run.exchange_us * 1e-6;
    p->objective = objective;
    p->n_freq = SYNTH_DIRECT_NF;
    const double v = s->run.speed_mps, n0 = 0.1;
    p->f_lo_hz = s->road.n_min_cpm * v;
    p->f_hi_hz = s->road.n_max_cpm * v;
    /* G_zr(f) = G_d(f / v) / v with G_d(n) = G_d(n0) (n / n0)^-2: the road
     * velocity's PSD (2 pi f)^2 G_zr(f) is flat */
    p->road_vel_psd = 4.0 * M_PI * M_PI * road_iso_gd0(s->road.iso_class) * n0 * n0 * v;
    p->own_delay_s = 1.5 * p->period_s;
    p->margin_extra_s = 10e-3;
    p->u_max_n = s->controller.u_max_n;
    p->z1_max_m = s->controller.z1_max_m;
    p->z2_max_m = s->controller.z2_max_m;
    p->td_factor = 1.2;
    p->td_passive_m = 1.0; /* no TD bound while the passive DVAS's own is computed */
    double zero[SYNTH_N] = {0};
    struct synth_direct_eval e;
    if (synth_direct_evaluate(d, p, zero, &e, err) < 0)
        return -1;
    p->td_passive_m = e.td;
    return 0;
}

/* The RMS values of the closed loop with gain k (10 entries, the contact's 0). */
static int direct_rms(const struct synth_design *d, const struct synth_direct_params *p, const double *k,
                      struct synth_direct_eval *e, struct ives_err *err)
{
    const int n = SYNTH_NP;
    double sum[5] = {0}, prev[5] = {0}, f_prev = 0.0;
    const double ratio = pow(p->f_hi_hz / p->f_lo_hz, 1.0 / (p->n_freq - 1));
    for (int i = 0; i < p->n_freq; i++) {
        double f = p->f_lo_hz * pow(ratio, i), w = 2.0 * M_PI * f;
        double complex s = I * w;
        double complex dl = cexp(-s * (p->tau_d_s + p->period_s)) * (1.0 - cexp(-s * p->period_s)) / (s * p->period_s);
        lapack_complex_double m[SYNTH_NP * SYNTH_NP], x[SYNTH_NP];
        lapack_int piv[SYNTH_NP];
        for (int r = 0; r < n; r++) {
            for (int c = 0; c < n; c++)
                m[r * n + c] = (r == c ? s : 0.0) - d->ac[r * n + c] - d->buc[r] * dl * k[c];
            x[r] = d->bwc[r * SYNTH_NW + 0];
        }
        lapack_int info = LAPACKE_zgesv(LAPACK_ROW_MAJOR, n, 1, m, n, piv, x, 1);
        if (info != 0)
            return ives_err_set(err, "direct design: the closed loop is singular at %g Hz (zgesv %d)", f, (int)info);
        double complex kx = 0.0, sma = 0.0, rs = 0.0, td = 0.0;
        for (int c = 0; c < n; c++) {
            kx += k[c] * x[c];
            sma += d->c1c[0 * n + c] * x[c];
            rs += d->c2c[0 * n + c] * x[c];
            td += d->c2c[1 * n + c] * x[c];
        }
        double complex u = dl * kx;
        sma += d->d1[0] * u;
        double wk = ives_wk_gain(f);
        double g[5] = {cabs(sma) * cabs(sma), cabs(sma) * cabs(sma) * wk * wk, cabs(u) * cabs(u),
                       cabs(rs * p->z1_max_m) * cabs(rs * p->z1_max_m), cabs(td * p->z2_max_m) * cabs(td * p->z2_max_m)};
        for (int q = 0; q < 5 && i > 0; q++)
            sum[q] += 0.5 * (g[q] + prev[q]) * (f - f_prev);
        memcpy(prev, g, sizeof prev);
        f_prev = f;
    }
    e->sma = sqrt(sum[0] * p->road_vel_psd);
    e->sma_wk = sqrt(sum[1] * p->road_vel_psd);
    e->u = sqrt(sum[2] * p->road_vel_psd);
    e->rs = sqrt(sum[3] * p->road_vel_psd);
    e->td = sqrt(sum[4] * p->road_vel_psd);
    return 0;
}

void synth_direct_constraints(const struct synth_direct_params *p, const struct synth_direct_eval *e, double c[4])
{
    double need = p->tau_d_s + p->own_delay_s + p->margin_extra_s;
    /* an infinite margin meets any need; 0 (unstable at tau = 0) misses it all */
    c[0] = isinf(e->margin_s) ? -1.0 : (need - e->margin_s) / need;
    c[1] = 3.0 * e->u / p->u_max_n - 1.0;
    c[2] = 3.0 * e->rs / p->z1_max_m - 1.0;
    c[3] = e->td / (p->td_factor * p->td_passive_m) - 1.0;
}

int synth_direct_evaluate(const struct synth_design *d, const struct synth_direct_params *p, const double k[SYNTH_N],
                          struct synth_direct_eval *e, struct ives_err *err)
{
    memset(e, 0, sizeof *e);
    struct loop_system ls;
    synth_plant_loop(d, k, &ls);
    struct loop_report r;
    if (loop_analyse_margin(&ls, DIRECT_F_MIN_HZ, DIRECT_F_MAX_HZ, &r, err) < 0)
        return -1;
    e->stable = r.closed_loop_stable;
    e->margin_s = r.closed_loop_stable ? r.delay_margin_s : 0.0;
    if (direct_rms(d, p, ls.k, e, err) < 0)
        return -1;
    e->objective = p->objective == SYNTH_OBJ_SMA_WK ? e->sma_wk : e->sma;
    double c[4];
    synth_direct_constraints(p, e, c);
    e->worst = c[0];
    for (int i = 1; i < 4; i++)
        e->worst = fmax(e->worst, c[i]);
    return 0;
}

/* NLopt's view: gains scaled to order 1, the last evaluation cached so that
 * the objective and the constraints of one point cost one evaluation. */
struct direct_problem {
    const struct synth_design *d;
    const struct synth_direct_params *p;
    double scale[SYNTH_N];
    double x_cached[SYNTH_N];
    bool have_cache;
    struct synth_direct_eval cached;
    double obj_ref;               /* the passive loop's objective, to normalise */
    struct ives_err err;
    bool failed;
    int evals;
};

static const struct synth_direct_eval *direct_at(struct direct_problem *q, const double *x)
{
    if (q->have_cache && memcmp(x, q->x_cached, sizeof q->x_cached) == 0)
        return &q->cached;
    double k[SYNTH_N];
    for (int i = 0; i < SYNTH_N; i++)
        k[i] = x[i] * q->scale[i];
    if (synth_direct_evaluate(q->d, q->p, k, &q->cached, &q->err) < 0) {
        q->failed = true;
        q->have_cache = false;
        return NULL;
    }
    memcpy(q->x_cached, x, sizeof q->x_cached);
    q->have_cache = true;
    q->evals++;
    return &q->cached;
}

static double direct_objective(unsigned n, const double *x, double *grad, void *data)
{
    (void)n;
    (void)grad;
    struct direct_problem *q = data;
    const struct synth_direct_eval *e = direct_at(q, x);
    if (!e)
        return HUGE_VAL; /* q->failed: reported after nlopt_optimize returns */
    /* a loop that the delay destabilises has no RMS: its figures mean nothing */
    if (!e->stable || e->margin_s <= q->p->tau_d_s + q->p->own_delay_s)
        return 10.0;
    return e->objective / q->obj_ref;
}

static void direct_constraints(unsigned m, double *result, unsigned n, const double *x, double *grad, void *data)
{
    (void)m;
    (void)n;
    (void)grad;
    struct direct_problem *q = data;
    const struct synth_direct_eval *e = direct_at(q, x);
    if (!e) {
        for (int i = 0; i < 4; i++)
            result[i] = HUGE_VAL;
        return;
    }
    synth_direct_constraints(q->p, e, result);
}

int synth_direct_linear(const struct synth_design *d, const struct synth_direct_params *p,
                        const double (*starts)[SYNTH_N], int n_starts, double best[SYNTH_N],
                        struct synth_direct_eval *best_eval, int *evals, struct ives_err *err)
{
    struct direct_problem q = {.d = d, .p = p};
    for (int i = 0; i < SYNTH_N; i++) {
        double s = 0.0;
        for (int j = 0; j < n_starts; j++)
            s = fmax(s, fabs(starts[j][i]));
        q.scale[i] = s > 0.0 ? s : 1e3;
    }
    double zero[SYNTH_N] = {0};
    struct synth_direct_eval e0;
    if (synth_direct_evaluate(d, p, zero, &e0, err) < 0)
        return -1;
    q.obj_ref = e0.objective;
    int found = -1; /* -1: nothing yet, 0: only infeasible points, 1: feasible */
    *evals = 0;
    for (int j = 0; j < n_starts; j++) {
        nlopt_opt opt = nlopt_create(NLOPT_LN_COBYLA, SYNTH_N);
        if (!opt)
            return ives_err_set(err, "direct design: nlopt_create failed");
        const double tol[4] = {1e-6, 1e-6, 1e-6, 1e-6};
        double x[SYNTH_N], fx = 0.0;
        for (int i = 0; i < SYNTH_N; i++)
            x[i] = starts[j][i] / q.scale[i];
        nlopt_set_min_objective(opt, direct_objective, &q);
        nlopt_add_inequality_mconstraint(opt, 4, direct_constraints, &q, tol);
        nlopt_set_xtol_rel(opt, 1e-5);
        nlopt_set_maxeval(opt, DIRECT_MAXEVAL);
        nlopt_set_initial_step1(opt, 0.25);
        q.have_cache = false;
        nlopt_result res = nlopt_optimize(opt, x, &fx);
        nlopt_destroy(opt);
        if (q.failed) {
            *err = q.err;
            return -1;
        }
        if (res < 0 && res != NLOPT_ROUNDOFF_LIMITED)
            continue; /* this start failed in NLopt; the others may not */
        const struct synth_direct_eval *e = direct_at(&q, x);
        if (!e) {
            *err = q.err;
            return -1;
        }
        bool feasible = e->worst <= 1e-6;
        bool better = found < 0 || (feasible && (found == 0 || e->objective < best_eval->objective)) ||
                      (!feasible && found == 0 && e->worst < best_eval->worst);
        if (better) {
            for (int i = 0; i < SYNTH_N; i++)
                best[i] = x[i] * q.scale[i];
            *best_eval = *e;
            found = feasible ? 1 : (found == 1 ? 1 : 0);
        }
    }
    *evals = q.evals;
    if (found < 0)
        return ives_err_set(err, "direct design: NLopt failed from every start");
    return found;
}

int synth_direct_bench_init(struct synth_direct_bench *b, const struct ives_scenario *s, const int *seeds,
                            int n_seeds, int threads, struct ives_err *err)
{
    memset(b, 0, sizeof *b);
    if (n_seeds < 1 || n_seeds > SYNTH_DIRECT_MAX_SEEDS)
        return ives_err_set(err, "direct design: %d road seeds (1 to %d)", n_seeds, SYNTH_DIRECT_MAX_SEEDS);
    b->s = *s;
    b->s.origins = NULL; /* not the caller's to free */
    /* nothing after the RMS window enters a figure */
    b->s.run.duration_s = s->run.rms_end_s;
    b->threads = threads < 1 ? 1 : threads;
    for (int i = 0; i < n_seeds; i++) {
        struct ives_scenario si = b->s;
        si.road.seed = seeds[i];
        b->seeds[i] = seeds[i];
        if (sim_road_create(&si, &b->roads[i], err) < 0) {
            synth_direct_bench_free(b);
            return -1;
        }
        b->n_seeds = i + 1;
    }
    return 0;
}

void synth_direct_bench_free(struct synth_direct_bench *b)
{
    for (int i = 0; i < b->n_seeds; i++)
        road_model_free(b->roads[i]);
    b->n_seeds = 0;
}

int synth_direct_simulate(const struct synth_direct_bench *b, const double *k, double tau_ms,
                          struct synth_direct_sim *out, struct ives_err *err)
{
    struct ives_run_spec spec;
    memset(&spec, 0, sizeof spec);
    spec.case_no = k ? 3 : 2;
    spec.structure = k ? PLANT_ASS_DVAS : PLANT_DVAS;
    spec.tau_ms = k ? tau_ms : 0.0;
    spec.uemf = b->s.run.uemf;
    struct controller_gains g;
    memset(&g, 0, sizeof g);
    snprintf(g.name, sizeof g.name, "direct-candidate");
    if (k)
        memcpy(g.k, k, sizeof g.k);
    struct sim_job jobs[SYNTH_DIRECT_MAX_SEEDS];
    struct ives_run_result res[SYNTH_DIRECT_MAX_SEEDS];
    for (int i = 0; i < b->n_seeds; i++)
        jobs[i] = (struct sim_job){.road = b->roads[i], .spec = &spec, .gains = k ? &g : NULL};
    if (sim_run_jobs(&b->s, jobs, NULL, res, NULL, b->n_seeds, b->threads, err) < 0)
        return -1;
    memset(out, 0, sizeof *out);
    for (int i = 0; i < b->n_seeds; i++) {
        out->sma += res[i].rms.sma / b->n_seeds;
        out->sma_wk += res[i].rms.sma_wk / b->n_seeds;
        out->ecc += res[i].rms.ecc / b->n_seeds;
        out->rs += res[i].rms.rs / b->n_seeds;
        out->td += res[i].rms.td / b->n_seeds;
        out->peak_rs = fmax(out->peak_rs, res[i].peak.rs);
        out->peak_u = fmax(out->peak_u, res[i].peak.u);
        out->saturated = fmax(out->saturated, res[i].saturated);
        ives_run_result_free(&res[i]);
    }
    return 0;
}

/* The refinement's view: the gains as k_lin + x * scale. */
struct refine_problem {
    const struct synth_design *d;
    const struct synth_direct_params *p;
    const struct synth_direct_bench *b;
    const struct synth_direct_sim *dvas;
    double k_lin[SYNTH_N], scale[SYNTH_N];
    double x_cached[SYNTH_N];
    bool have_cache;
    double obj, c[4];              /* of the cached point */
    struct synth_direct_sim sim;
    double best_obj;               /* the best feasible point so far */
    double best_k[SYNTH_N];
    struct synth_direct_sim best_sim;
    bool have_best;
    struct synth_direct_sim start_sim;   /* k_lin's own, the first evaluation */
    bool start_simulated;
    int evals, max_evals;
    struct ives_err err;
    bool failed;
};

static int refine_at(struct refine_problem *q, const double *x)
{
    if (q->have_cache && memcmp(x, q->x_cached, sizeof q->x_cached) == 0)
        return 0;
    if (q->failed)
        return -1;
    double k[SYNTH_N];
    for (int i = 0; i < SYNTH_N; i++)
        k[i] = q->k_lin[i] + x[i] * q->scale[i];
    struct synth_direct_eval e;
    if (synth_direct_evaluate(q->d, q->p, k, &e, &q->err) < 0)
        goto fail;
    double c_lin[4];
    synth_direct_constraints(q->p, &e, c_lin);
    q->c[0] = c_lin[0];
    if (q->c[0] > 0.0) {
        /* the simulation of a loop the delay destabilises is not run: its
         * figures mean nothing, and it may not finish */
        q->obj = 10.0;
        q->c[1] = q->c[2] = q->c[3] = 1.0;
    } else {
        if (synth_direct_simulate(q->b, k, q->p->tau_d_s * 1e3, &q->sim, &q->err) < 0)
            goto fail;
        double obj = q->p->objective == SYNTH_OBJ_SMA_WK ? q->sim.sma_wk : q->sim.sma;
        double ref = q->p->objective == SYNTH_OBJ_SMA_WK ? q->dvas->sma_wk : q->dvas->sma;
        q->obj = obj / ref;
        bool feasible = synth_direct_sim_constraints(q->p, &q->sim, q->dvas, q->c + 1);
        if (q->evals == 0) {
            q->start_sim = q->sim;
            q->start_simulated = true;
        }
        if (feasible && (!q->have_best || q->obj < q->best_obj)) {
            q->have_best = true;
            q->best_obj = q->obj;
            memcpy(q->best_k, k, sizeof q->best_k);
            q->best_sim = q->sim;
        }
    }
    memcpy(q->x_cached, x, sizeof q->x_cached);
    q->have_cache = true;
    q->evals++;
    return 0;
fail:
    q->failed = true;
    q->have_cache = false;
    return -1;
}

static double refine_objective(unsigned n, const double *x, double *grad, void *data)
{
    (void)n;
    (void)grad;
    struct refine_problem *q = data;
    if (refine_at(q, x) < 0)
        return HUGE_VAL;
    return q->obj;
}

static void refine_constraints(unsigned m, double *result, unsigned n, const double *x, double *grad, void *data)
{
    (void)m;
    (void)n;
    (void)grad;
    struct refine_problem *q = data;
    if (refine_at(q, x) < 0) {
        for (int i = 0; i < 4; i++)
            result[i] = HUGE_VAL;
        return;
    }
    memcpy(result, q->c, sizeof q->c);
}

bool synth_direct_sim_constraints(const struct synth_direct_params *p, const struct synth_direct_sim *x,
                                  const struct synth_direct_sim *dvas, double c[3])
{
    /* no saturation: peak |u| below the limit, and no record at it */
    c[0] = x->peak_u / p->u_max_n - 0.999 + x->saturated;
    c[1] = x->peak_rs / p->z1_max_m - 1.0;
    c[2] = x->td / (p->td_factor * dvas->td) - 1.0;
    return c[0] <= 0.0 && c[1] <= 0.0 && c[2] <= 0.0;
}

int synth_direct_refine(const struct synth_design *d, const struct synth_direct_params *p,
                        const struct synth_direct_bench *b, const struct synth_direct_sim *dvas,
                        const double k_lin[SYNTH_N], int max_evals, double k_out[SYNTH_N],
                        struct synth_direct_sim *sim_out, struct synth_direct_sim *start_sim, int *evals,
                        struct ives_err *err)
{
    struct refine_problem q = {.d = d, .p = p, .b = b, .dvas = dvas, .max_evals = max_evals};
    memcpy(q.k_lin, k_lin, sizeof q.k_lin);
    double kmax = 0.0;
    for (int i = 0; i < SYNTH_N; i++)
        kmax = fmax(kmax, fabs(k_lin[i]));
    /* relative steps on each gain; a zero gain moves on the scale of the others */
    for (int i = 0; i < SYNTH_N; i++)
        q.scale[i] = fabs(k_lin[i]) > 1e-3 * kmax ? fabs(k_lin[i]) : 1e-3 * (kmax > 0.0 ? kmax : 1.0);
    double x[SYNTH_N] = {0}, fx = 0.0;
    /* the start itself is the first point, and the fallback */
    if (refine_at(&q, x) < 0) {
        *err = q.err;
        return -1;
    }
    /* a loop the delay destabilises was not simulated: its figures are run
     * here only to be shown */
    if (!q.start_simulated && synth_direct_simulate(b, k_lin, p->tau_d_s * 1e3, &q.start_sim, err) < 0)
        return -1;
    *start_sim = q.start_sim;
    /* NLopt takes maxeval 0 for "no limit" */
    if (max_evals > 0) {
        nlopt_opt opt = nlopt_create(NLOPT_LN_COBYLA, SYNTH_N);
        if (!opt)
            return ives_err_set(err, "direct design: nlopt_create failed");
        const double tol[4] = {1e-6, 1e-6, 1e-6, 1e-6};
        nlopt_set_min_objective(opt, refine_objective, &q);
        nlopt_add_inequality_mconstraint(opt, 4, refine_constraints, &q, tol);
        nlopt_set_xtol_rel(opt, 1e-3);
        nlopt_set_maxeval(opt, max_evals);
        nlopt_set_initial_step1(opt, 0.1);
        nlopt_result res = nlopt_optimize(opt, x, &fx);
        nlopt_destroy(opt);
        (void)res; /* a stop on maxeval is the normal end; the best point seen is kept */
    }
    *evals = q.evals;
    if (q.failed) {
        *err = q.err;
        return -1;
    }
    if (q.have_best) {
        memcpy(k_out, q.best_k, sizeof q.best_k);
        *sim_out = q.best_sim;
        return 1;
    }
    memcpy(k_out, k_lin, sizeof q.k_lin);
    *sim_out = q.start_sim;
    return 0;
}
