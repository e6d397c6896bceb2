/*
 * ives-synth: the controller gains from the project's own solution of the
 * paper's LMIs, and a check of any gains file.
 *
 *   ives-synth SCENARIO.ini [--set section.key=value ...] [--out DIR]
 *       solves eqs. 33-34 (K_c, gamma_c) and eqs. 31-32 over the eta search
 *       (K_t, gamma_t), and writes DIR/ours-kc.json and DIR/ours-kt.json;
 *   ives-synth SCENARIO.ini --method direct --tau-ms T [--objective sma|sma_wk]
 *              [--start GAINS.json ...] [--evals N] [--jobs N] [--out DIR]
 *       the direct design with the exact delay T (synth_direct.h): on the
 *       linear model from zero and each start, then refined on simulated runs
 *       on road seeds 1-4, and reported on seeds 5-8; writes
 *       DIR/direct-tauT.json (DIR/direct-wk-tauT.json for sma_wk);
 *   ives-synth --check GAINS.json [SCENARIO.ini] [--set ...] [--json FILE]
 *       reports, on eq. 23's design model and on the simulated plant
 *       linearised at the operating point: closed-loop eigenvalues, the exact
 *       delay margin, the H-infinity norm w -> z1, and whether |z2| <= 1 holds
 *       along the scenario (a simulated run of case 4's structure).
 */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "ives_args.h"
#include "ives_clock.h"
#include "ives_err.h"
#include "ives_file.h"
#include "ives_gains.h"
#include "ives_num.h"
#include "ives_report.h"
#include "ives_scenario.h"
#include "loop_analysis.h"
#include "road_model.h"
#include "sim_runner.h"
#include "synth_direct.h"
#include "synth_model.h"
#define SYNTH_F_MIN_HZ 1e-3
#define SYNTH_F_MAX_HZ 5e3

static void synth_usage(FILE *f)
{
    fprintf(f, "usage: ives-synth SCENARIO.ini [--set section.key=value ...] [--out DIR]\n"
               "       ives-synth SCENARIO.ini --method direct --tau-ms T [--objective sma|sma_wk]\n"
               "                  [--start GAINS.json ...] [--evals N] [--jobs N] [--set ...] [--out DIR]\n"
               "       ives-synth --check GAINS.json [SCENARIO.ini] [--set section.key=value ...] [--json FILE]\n");
}

/* Writes a gains file atomically. */
static int synth_write_gains(const char *path, const char *name, const char *source,
                             const struct synth_gains *g, const char *hash, struct ives_err *err)
{
    cJSON *root = cJSON_CreateObject();
    if (!root)
        return ives_err_set(err, "%s: out of memory", path);
    cJSON_AddStringToObject(root, "name", name);
    cJSON_AddItemToObject(root, "K", cJSON_CreateDoubleArray(g->k, SYNTH_N));
    /* a direct design has no H-infinity bound and no CSDP solve */
    if (!isnan(g->gamma))
        cJSON_AddNumberToObject(root, "gamma", g->gamma);
    cJSON_AddNumberToObject(root, "tau_max_ms", g->tau_max_s * 1e3);
    if (!isnan(g->eta))
        cJSON_AddNumberToObject(root, "eta", g->eta);
    if (!isnan(g->rho))
        cJSON_AddNumberToObject(root, "rho", g->rho);
    cJSON_AddStringToObject(root, "plant_hash", hash);
    cJSON *sol = isnan(g->gamma) ? NULL : cJSON_AddObjectToObject(root, "solver");
    if (sol) {
        cJSON_AddStringToObject(sol, "name", "CSDP");
        cJSON_AddNumberToObject(sol, "status", g->solver.status);
        cJSON_AddStringToObject(sol, "status_text", g->solver.status_text ? g->solver.status_text : "");
        cJSON_AddNumberToObject(sol, "rel_gap", g->solver.rel_gap);
        cJSON_AddNumberToObject(sol, "primal_obj", g->solver.primal_obj);
        cJSON_AddNumberToObject(sol, "dual_obj", g->solver.dual_obj);
    }
    cJSON_AddStringToObject(root, "source", source);
    char *text = cJSON_Print(root);
    cJSON_Delete(root);
    if (!text)
        return ives_err_set(err, "%s: out of memory", path);
    int rc = ives_file_write(path, "--out", text, err);
    cJSON_free(text);
    return rc;
}

static void print_gains(const char *label, const struct synth_gains *g)
{
    printf("%s: gamma = %.6g, solver status %d (%s), relative gap %.2e, largest LMI eigenvalue %.3g\n  K =",
           label, g->gamma, g->solver.status, g->solver.status_text ? g->solver.status_text : "?",
           g->solver.rel_gap, g->lmi_max_eig);
    for (int j = 0; j < SYNTH_N; j++)
        printf(" %.6g", g->k[j]);
    printf("\n");
}

#define SYNTH_MAX_TRIALS 1024

/* Every feasible point of a search, kept for the selection by simulation. */
struct synth_trials {
    struct synth_gains g[SYNTH_MAX_TRIALS];
    int n;
};

static void keep_trial(void *user, const struct synth_gains *g)
{
    struct synth_trials *t = user;
    printf("  %-10.4g %-10.4g %-7d %-6d %-12.6g %-10.3g %s\n", g->rho, g->eta, g->solver.status,
           g->solver.iterations, g->gamma, g->lmi_max_eig, synth_feasible(g) ? "feasible" : "-");
    if (synth_feasible(g) && t->n < SYNTH_MAX_TRIALS)
        t->g[t->n++] = *g;
}

static int by_gamma(const void *a, const void *b)
{
    const struct synth_gains *x = a, *y = b;
    return (x->gamma > y->gamma) - (x->gamma < y->gamma);
}

static int synth_z2_along(const struct ives_scenario *s, const struct controller_gains *g,
                          double z2max[SYNTH_NZ2], struct ives_err *err);

/*
 * rho sets how hard eq. 32/34 bounds z2, so the least gamma alone would pick
 * the smallest rho and drop the constraint. We keep, of the feasible points in
 * order of gamma, the first whose time-domain constraint |z2| <= 1 holds along
 * the scenario (a simulated run of case 4's structure at tau = 0): the least
 * gamma that meets eq. 24 in the run it is designed for.
 */
static int synth_select(const struct ives_scenario *s, struct synth_trials *t, const char *name,
                        struct synth_gains *best, struct ives_err *err)
{
    qsort(t->g, (size_t)t->n, sizeof t->g[0], by_gamma);
    for (int i = 0; i < t->n; i++) {
        struct controller_gains cg;
        memset(&cg, 0, sizeof cg);
        snprintf(cg.name, sizeof cg.name, "%s", name);
        memcpy(cg.k, t->g[i].k, sizeof cg.k);
        double z2[SYNTH_NZ2];
        if (synth_z2_along(s, &cg, z2, err) < 0)
            return -1;
        int ok = z2[0] <= 1.0 && z2[1] <= 1.0 && z2[2] <= 1.0;
        printf("  %s candidate rho = %g, eta = %g, gamma = %.6g: max |RS|/z1_max %.3f, |TD|/z2_max %.3f, "
               "|u|/u_max %.3f: %s\n", name, t->g[i].rho, t->g[i].eta, t->g[i].gamma, z2[0], z2[1], z2[2],
               ok ? "|z2| <= 1 holds, selected" : "|z2| <= 1 fails");
        if (ok) {
            *best = t->g[i];
            return 1;
        }
    }
    return 0;
}

static int write_one(const char *outdir, const char *name, const char *what, const char *scenario_path,
                     const struct synth_gains *g, const char *hash, double tau_ms)
{
    struct ives_err err;
    char path[CFG_PATH_MAX + 32], source[CFG_PATH_MAX + 256];
    snprintf(source, sizeof source, "ives-synth %s: %s, tau_max = %g ms",
             scenario_path ? scenario_path : "(defaults)", what, tau_ms);
    int n = snprintf(path, sizeof path, "%s/%s.json", outdir, name);
    if (n < 0 || (size_t)n >= sizeof path) {
        fprintf(stderr, "ives-synth: %s: path too long\n", outdir);
        return -1;
    }
    if (synth_write_gains(path, name, source, g, hash, &err) < 0) {
        fprintf(stderr, "ives-synth: %s\n", err.msg);
        return -1;
    }
    printf("wrote %s\n", path);
    return 0;
}

/* What every design needs first: the output folder (if any), the design
 * model and the plant's hash; 0, or 1 after printing why not. */
static int synth_prepare(const struct ives_scenario *s, const char *outdir, struct synth_design *d,
                         char hash[IVES_PLANT_HASH_LEN])
{
    struct ives_err err;
    if (outdir && mkdir(outdir, 0777) != 0 && access(outdir, W_OK) != 0) {
        fprintf(stderr, "ives-synth: %s: cannot create or write\n", outdir);
        return 1;
    }
    if (synth_design_model(s, d, &err) < 0) {
        fprintf(stderr, "ives-synth: %s\n", err.msg);
        return 1;
    }
    ives_plant_hash(s, hash);
    return 0;
}

static int synth_run(const struct ives_scenario *s, const char *outdir, const char *scenario_path)
{
    struct ives_err err;
    struct synth_design d;
    char hash[IVES_PLANT_HASH_LEN];
    if (synth_prepare(s, outdir, &d, hash) != 0)
        return 1;
    printf("synthesis model: eq. 23 with the contact linearised at %g m/s: k = %.5g N/m, c = %.5g N*s/m\n",
           s->run.speed_mps, d.k_contact, d.c_contact);
    struct synth_trials *trials = malloc(sizeof *trials);
    if (!trials) {
        fprintf(stderr, "ives-synth: out of memory\n");
        return 1;
    }
    int rc = 1;
    struct synth_gains kc, kt, scratch;

    printf("eqs. 33-34 (delay-free), rho over [%g, %g] (%d points):\n  %-10s %-10s %-7s %-6s %-12s %-10s\n",
           s->synth.rho_min, s->synth.rho_max, s->synth.rho_points, "rho", "eta", "status", "iter", "gamma",
           "max eig");
    double t0 = ives_clock_s();
    trials->n = 0;
    if (synth_search_delay_free(&d, &s->synth, &scratch, keep_trial, trials, &err) < 0) {
        fprintf(stderr, "ives-synth: delay-free design: %s\n", err.msg);
        goto out_free_trials;
    }
    int found_c = synth_select(s, trials, "ours-kc", &kc, &err);
    if (found_c < 0) {
        fprintf(stderr, "ives-synth: %s\n", err.msg);
        goto out_free_trials;
    }
    double t_kc = ives_clock_s() - t0;
    if (found_c) {
        print_gains("K_c", &kc);
        printf("  rho = %g; wall time %.3f s for the search and the selection\n", kc.rho, t_kc);
    } else {
        printf("K_c: no feasible point meets |z2| <= 1 along the scenario (%.3f s)\n", t_kc);
    }

    double tau = s->synth.tau_max_ms * 1e-3;
    printf("eqs. 31-32 (delay-dependent), tau_max = %g ms, rho over [%g, %g] (%d), eta over [%g, %g] (%d):\n"
           "  %-10s %-10s %-7s %-6s %-12s %-10s\n", s->synth.tau_max_ms, s->synth.rho_min, s->synth.rho_max,
           s->synth.rho_points, s->synth.eta_min, s->synth.eta_max, s->synth.eta_points, "rho", "eta", "status",
           "iter", "gamma", "max eig");
    t0 = ives_clock_s();
    trials->n = 0;
    if (synth_search_delay_dependent(&d, &s->synth, tau, &scratch, keep_trial, trials, &err) < 0) {
        fprintf(stderr, "ives-synth: delay-dependent design: %s\n", err.msg);
        goto out_free_trials;
    }
    int found_t = synth_select(s, trials, "ours-kt", &kt, &err);
    if (found_t < 0) {
        fprintf(stderr, "ives-synth: %s\n", err.msg);
        goto out_free_trials;
    }
    double t_kt = ives_clock_s() - t0;
    if (found_t) {
        print_gains("K_t", &kt);
        printf("  rho = %g, eta = %g; wall time %.3f s for the search and the selection\n", kt.rho, kt.eta, t_kt);
    } else {
        printf("K_t: no feasible (rho, eta) at tau_max = %g ms meets |z2| <= 1 along the scenario (%.3f s)\n",
               s->synth.tau_max_ms, t_kt);
    }
    if (outdir) {
        if (found_c && write_one(outdir, "ours-kc", "eqs. 33-34 (delay-free)", scenario_path, &kc, hash, 0.0) < 0)
            goto out_free_trials;
        if (found_t && write_one(outdir, "ours-kt", "eqs. 31-32 (delay-dependent)", scenario_path, &kt, hash,
                                 s->synth.tau_max_ms) < 0)
            goto out_free_trials;
    }
    /* an infeasible design is a result, not an error; no file is written for it */
    rc = found_c && found_t ? 0 : 3;

out_free_trials:
    free(trials);
    return rc;
}

static cJSON *report_json(const struct loop_report *r)
{
    cJSON *o = cJSON_CreateObject();
    if (!o)
        return NULL;
    cJSON_AddBoolToObject(o, "closed_loop_stable", r->closed_loop_stable);
    cJSON_AddNumberToObject(o, "max_real_eig", r->max_real_eig);
    /* JSON has no infinity: an infinite margin or norm is written as null */
    if (isfinite(r->delay_margin_s))
        cJSON_AddNumberToObject(o, "delay_margin_ms", r->delay_margin_s * 1e3);
    else
        cJSON_AddNullToObject(o, "delay_margin_ms");
    if (isfinite(r->crossover_hz))
        cJSON_AddNumberToObject(o, "crossover_hz", r->crossover_hz);
    else
        cJSON_AddNullToObject(o, "crossover_hz");
    if (isfinite(r->hinf_norm))
        cJSON_AddNumberToObject(o, "hinf_norm", r->hinf_norm);
    else
        cJSON_AddNullToObject(o, "hinf_norm");
    return o;
}

static void print_report(const char *label, const struct loop_report *r)
{
    printf("  %-7s stable %-3s max Re(eig) %10.4g 1/s  delay margin %10.4g ms at %8.3g Hz  H-inf %10.4g\n",
           label, r->closed_loop_stable ? "yes" : "no", r->max_real_eig, r->delay_margin_s * 1e3,
           r->crossover_hz, r->hinf_norm);
}

/* |z2| along the scenario: case 4's structure with these gains, tau = 0. */
static int synth_z2_along(const struct ives_scenario *s, const struct controller_gains *g,
                          double z2max[SYNTH_NZ2], struct ives_err *err)
{
    struct road_model *road = NULL;
    if (sim_road_create(s, &road, err) < 0)
        return -1;
    struct ives_run_spec spec;
    memset(&spec, 0, sizeof spec);
    spec.case_no = 4;
    spec.structure = PLANT_ASS_DVAS;
    spec.tau_ms = 0.0;
    spec.uemf = s->run.uemf;
    struct ives_run_result res;
    int rc = sim_run(s, road, &spec, g, NULL, &res, NULL, err);
    road_model_free(road);
    if (rc < 0)
        return -1;
    z2max[0] = res.peak.rs / s->controller.z1_max_m;
    z2max[1] = res.peak.td / s->controller.z2_max_m;
    z2max[2] = res.peak.u / s->controller.u_max_n;
    ives_run_result_free(&res);
    return 0;
}

static int synth_check(const struct ives_scenario *s, const char *gains_path, const char *json_path)
{
    struct ives_err err;
    struct controller_gains g;
    if (ives_gains_load(gains_path, &g, &err) < 0) {
        fprintf(stderr, "ives-synth: %s\n", err.msg);
        return 1;
    }
    char hash[IVES_PLANT_HASH_LEN];
    ives_plant_hash(s, hash);
    if (g.plant_hash[0] && strcmp(g.plant_hash, hash) != 0) {
        fprintf(stderr, "ives-synth: %s was designed for the plant %s, but this scenario's plant is %s\n",
                gains_path, g.plant_hash, hash);
        return 1;
    }
    struct synth_design d;
    if (synth_design_model(s, &d, &err) < 0) {
        fprintf(stderr, "ives-synth: %s\n", err.msg);
        return 1;
    }
    struct loop_system design, plant;
    synth_design_loop(&d, g.k, &design);
    synth_plant_loop(&d, g.k, &plant);
    double kc = d.k_contact, cc = d.c_contact;
    struct loop_report rd, rp;
    double z2[SYNTH_NZ2];
    if (loop_analyse(&design, SYNTH_F_MIN_HZ, SYNTH_F_MAX_HZ, &rd, &err) < 0 ||
        loop_analyse(&plant, SYNTH_F_MIN_HZ, SYNTH_F_MAX_HZ, &rp, &err) < 0 ||
        synth_z2_along(s, &g, z2, &err) < 0) {
        fprintf(stderr, "ives-synth: %s\n", err.msg);
        return 1;
    }
    printf("gains %s (%s)\n", g.name, gains_path);
    printf("  contact linearised at static equilibrium, %g m/s: k = %.5g N/m, c = %.5g N*s/m\n",
           s->run.speed_mps, kc, cc);
    print_report("design", &rd);
    print_report("plant", &rp);
    /* the loop's own delay in a run: one controller period and half of the hold */
    double own_ms = 1.5 * s->controller.period_steps * s->run.exchange_us * 1e-3;
    double beyond_ms = rp.delay_margin_s * 1e3 - own_ms;
    printf("  plant delay margin beyond the loop's own %.2f ms (exchange and hold): %.4g ms\n", own_ms, beyond_ms);
    int z2ok = z2[0] <= 1.0 && z2[1] <= 1.0 && z2[2] <= 1.0;
    printf("  along the scenario (case 4 structure, tau = 0): max |RS|/z1_max %.3f, |TD|/z2_max %.3f, "
           "|u|/u_max %.3f: |z2| <= 1 %s\n", z2[0], z2[1], z2[2], z2ok ? "holds" : "does not hold");
    if (!json_path)
        return 0;
    cJSON *root = cJSON_CreateObject();
    cJSON *models = cJSON_AddObjectToObject(root, "models");
    cJSON_AddStringToObject(root, "gains", g.name);
    cJSON_AddItemToObject(models, "design", report_json(&rd));
    cJSON_AddItemToObject(models, "plant", report_json(&rp));
    cJSON_AddNumberToObject(root, "own_delay_ms", own_ms);
    if (isfinite(beyond_ms))
        cJSON_AddNumberToObject(root, "delay_margin_beyond_own_ms", beyond_ms);
    else
        cJSON_AddNullToObject(root, "delay_margin_beyond_own_ms");
    cJSON *zo = cJSON_AddObjectToObject(root, "z2_along_scenario");
    cJSON_AddNumberToObject(zo, "rs_over_z1max", z2[0]);
    cJSON_AddNumberToObject(zo, "td_over_z2max", z2[1]);
    cJSON_AddNumberToObject(zo, "u_over_umax", z2[2]);
    cJSON_AddBoolToObject(zo, "holds", z2ok);
    char *text = cJSON_Print(root);
    cJSON_Delete(root);
    int rc = 0;
    if (!text || ives_file_write(json_path, "--json", text, &err) < 0) {
        fprintf(stderr, "ives-synth: %s\n", text ? err.msg : "out of memory");
        rc = 1;
    }
    cJSON_free(text);
    return rc;
}

#define SYNTH_MAX_STARTS 8
#define SYNTH_DIRECT_EVALS 40   /* simulated evaluations of the refinement */

/* The road seeds the direct design is refined on, and those it is reported on. */
static const int synth_design_seeds[] = {1, 2, 3, 4};
static const int synth_report_seeds[] = {5, 6, 7, 8};
#define SYNTH_NSEEDS 4

struct synth_direct_opts {
    double tau_ms;
    const char *const *starts;
    int n_starts;
    int objective;
    int evals;
    int jobs;
};

/* The name of a direct design's gains ("direct-tau15", "direct-wk-tau15"),
 * and of its file in --out with ext ".json". */
static void synth_direct_name(char *buf, size_t len, int objective, double tau_ms, const char *ext)
{
    snprintf(buf, len, "direct%s-tau%g%s", objective == SYNTH_OBJ_SMA_WK ? "-wk" : "", tau_ms, ext);
}

static int synth_default_jobs(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > SIM_MAX_JOBS ? SIM_MAX_JOBS : (int)n;
}

static void print_direct_sim(const char *label, const struct synth_direct_sim *x, const struct synth_direct_sim *dvas,
                             const struct ives_scenario *s)
{
    printf("  %-28s SMA %7.4f m/s^2 (%+6.1f %% vs case 2)  W_k %7.4f (%+6.1f %%)  TD %6.3f x case 2  "
           "peak RS %5.3f z1_max  peak |u| %5.3f u_max  saturated %6.3f %%\n",
           label, x->sma, 100.0 * (x->sma / dvas->sma - 1.0), x->sma_wk, 100.0 * (x->sma_wk / dvas->sma_wk - 1.0),
           x->td / dvas->td, x->peak_rs / s->controller.z1_max_m, x->peak_u / s->controller.u_max_n,
           100.0 * x->saturated);
}

static void print_direct_eval(const char *label, const struct synth_direct_params *p, const struct synth_direct_eval *e)
{
    double c[4];
    synth_direct_constraints(p, e, c);
    printf("  %-28s SMA %7.4f  W_k %7.4f m/s^2  3 u_rms %6.0f N  3 RS_rms %6.2f mm  TD_rms %5.3f x passive DVAS  "
           "margin %s%.2f ms%s\n",
           label, e->sma, e->sma_wk, 3.0 * e->u, 3.0 * e->rs * 1e3, e->td / p->td_passive_m,
           isinf(e->margin_s) ? "infinite (" : "", isinf(e->margin_s) ? 0.0 : e->margin_s * 1e3,
           isinf(e->margin_s) ? ")" : "");
    printf("  %-28s constraints (<= 0 met): margin %.3f, u %.3f, RS %.3f, TD %.3f\n", "", c[0], c[1], c[2], c[3]);
}

/*
 * The direct design (docs/controller.md, "Direct design"): the linear design
 * from zero and every start, its refinement on the design seeds, and the
 * report on the other seeds, at tau_d and at tau_d + 20 %.
 */
static int synth_direct_run(const struct ives_scenario *s, const struct synth_direct_opts *o, const char *outdir,
                            const char *scenario_path)
{
    struct ives_err err;
    double period_ms = (double)s->controller.period_steps * s->run.exchange_us * 1e-3;
    double q = o->tau_ms / period_ms;
    if (fabs(q - round(q)) > 1e-9 * fmax(1.0, q)) {
        fprintf(stderr, "ives-synth: --tau-ms %g is not a whole multiple of the controller period %g ms\n",
                o->tau_ms, period_ms);
        return 2;
    }
    struct synth_design d;
    char hash[IVES_PLANT_HASH_LEN];
    if (synth_prepare(s, outdir, &d, hash) != 0)
        return 1;
    double starts[1 + SYNTH_MAX_STARTS][SYNTH_N];
    char start_names[512] = "zero";
    memset(starts[0], 0, sizeof starts[0]);
    for (int i = 0; i < o->n_starts; i++) {
        struct controller_gains g;
        if (ives_gains_load(o->starts[i], &g, &err) < 0) {
            fprintf(stderr, "ives-synth: --start: %s\n", err.msg);
            return 1;
        }
        if (g.plant_hash[0] && strcmp(g.plant_hash, hash) != 0) {
            fprintf(stderr, "ives-synth: --start %s was designed for the plant %s, but this scenario's plant is %s\n",
                    o->starts[i], g.plant_hash, hash);
            return 1;
        }
        memcpy(starts[1 + i], g.k, sizeof starts[0]);
        size_t used = strlen(start_names);
        snprintf(start_names + used, sizeof start_names - used, ", %s", g.name);
    }
    const char *obj_name = o->objective == SYNTH_OBJ_SMA_WK ? "sma_wk" : "sma";
    double t0 = ives_clock_s();
    struct synth_direct_params p;
    if (synth_direct_params_init(&p, &d, s, o->tau_ms * 1e-3, o->objective, &err) < 0) {
        fprintf(stderr, "ives-synth: %s\n", err.msg);
        return 1;
    }
    printf("direct design at tau_d = %g ms, objective %s, on the plant linearised at %g m/s "
           "(contact k = %.5g N/m, c = %.5g N*s/m)\n", o->tau_ms, obj_name, s->run.speed_mps, d.k_contact,
           d.c_contact);
    printf("  road: ISO 8608 class %c over %.3g-%.3g Hz; loop delay tau_d + %.2f ms of the exchange and hold; "
           "required margin %.2f ms\n", "ABCDEFGH"[s->road.iso_class], p.f_lo_hz, p.f_hi_hz, p.own_delay_s * 1e3,
           (p.tau_d_s + p.own_delay_s + p.margin_extra_s) * 1e3);
    struct synth_direct_eval e0, e_lin, e_ref;
    double zero[SYNTH_N] = {0}, k_lin[SYNTH_N], k_ref[SYNTH_N];
    if (synth_direct_evaluate(&d, &p, zero, &e0, &err) < 0) {
        fprintf(stderr, "ives-synth: %s\n", err.msg);
        return 1;
    }
    printf("linear model (RMS over the road band):\n");
    print_direct_eval("K = 0 (passive DVAS)", &p, &e0);
    int evals_lin = 0;
    int found = synth_direct_linear(&d, &p, (const double(*)[SYNTH_N])starts, 1 + o->n_starts, k_lin, &e_lin,
                                    &evals_lin, &err);
    if (found < 0) {
        fprintf(stderr, "ives-synth: %s\n", err.msg);
        return 1;
    }
    double t_lin = ives_clock_s() - t0;
    print_direct_eval(found ? "linear design" : "linear design (infeasible)", &p, &e_lin);
    printf("  from %s: %d evaluations, %.2f s\n", start_names, evals_lin, t_lin);

    /* the refinement on the simulation, design seeds */
    struct synth_direct_bench bench;
    if (synth_direct_bench_init(&bench, s, synth_design_seeds, SYNTH_NSEEDS, o->jobs, &err) < 0) {
        fprintf(stderr, "ives-synth: %s\n", err.msg);
        return 1;
    }
    int rc = 1;
    struct synth_direct_sim dvas_d, lin_d, ref_d, dvas_r, ref_r, ref_r12;
    if (synth_direct_simulate(&bench, NULL, 0.0, &dvas_d, &err) < 0)
        goto out_fail;
    int evals_ref = 0;
    int feasible =
        synth_direct_refine(&d, &p, &bench, &dvas_d, k_lin, o->evals, k_ref, &ref_d, &lin_d, &evals_ref, &err);
    if (feasible < 0)
        goto out_fail;
    double t_ref = ives_clock_s() - t0 - t_lin;
    if (synth_direct_evaluate(&d, &p, k_ref, &e_ref, &err) < 0)
        goto out_fail;
    printf("simulation, road seeds 1-4 (design), tau = %g ms, mean over the seeds:\n", o->tau_ms);
    print_direct_sim("case 2 (passive DVAS)", &dvas_d, &dvas_d, s);
    print_direct_sim("linear design", &lin_d, &dvas_d, s);
    print_direct_sim(feasible ? "refined design" : "refined design (infeasible)", &ref_d, &dvas_d, s);
    printf("  refinement: %d simulated evaluations of %d seeds, %.2f s\n", evals_ref, SYNTH_NSEEDS, t_ref);
    print_direct_eval("refined design, linear model", &p, &e_ref);
    /* the RMS integrals on a grid 8 times finer: a design that hid a narrow
     * peak between the design grid's frequencies would show here */
    struct synth_direct_params p_fine = p;
    p_fine.n_freq = 8 * p.n_freq;
    struct synth_direct_eval e_fine;
    if (synth_direct_evaluate(&d, &p_fine, k_ref, &e_fine, &err) < 0)
        goto out_fail;
    printf("  %-28s SMA %7.4f  W_k %7.4f m/s^2 on %d frequencies (design grid: %d): %+.2f %%\n", "", e_fine.sma,
           e_fine.sma_wk, p_fine.n_freq, p.n_freq, 100.0 * (e_fine.sma / e_ref.sma - 1.0));

    /* the report, on seeds the design never saw */
    double tau12 = round(1.2 * o->tau_ms / period_ms) * period_ms;
    synth_direct_bench_free(&bench);
    if (synth_direct_bench_init(&bench, s, synth_report_seeds, SYNTH_NSEEDS, o->jobs, &err) < 0 ||
        synth_direct_simulate(&bench, NULL, 0.0, &dvas_r, &err) < 0 ||
        synth_direct_simulate(&bench, k_ref, o->tau_ms, &ref_r, &err) < 0 ||
        synth_direct_simulate(&bench, k_ref, tau12, &ref_r12, &err) < 0)
        goto out_fail;
    printf("simulation, road seeds 5-8 (report), mean over the seeds:\n");
    print_direct_sim("case 2 (passive DVAS)", &dvas_r, &dvas_r, s);
    char label[64];
    snprintf(label, sizeof label, "design at tau = %g ms", o->tau_ms);
    print_direct_sim(label, &ref_r, &dvas_r, s);
    snprintf(label, sizeof label, "design at tau = %g ms (+20 %%)", tau12);
    print_direct_sim(label, &ref_r12, &dvas_r, s);
    printf("  K =");
    for (int j = 0; j < SYNTH_N; j++)
        printf(" %.6g", k_ref[j]);
    printf("\n  wall time %.2f s on %d threads\n", ives_clock_s() - t0, o->jobs);
    if (outdir) {
        char name[CONTROLLER_NAME_MAX], path[CFG_PATH_MAX + 64], source[CFG_PATH_MAX + 1024];
        synth_direct_name(name, sizeof name, o->objective, o->tau_ms, "");
        snprintf(path, sizeof path, "%s/%s.json", outdir, name);
        double obj_d = o->objective == SYNTH_OBJ_SMA_WK ? ref_d.sma_wk : ref_d.sma;
        double obj_r = o->objective == SYNTH_OBJ_SMA_WK ? ref_r.sma_wk : ref_r.sma;
        double dv_d = o->objective == SYNTH_OBJ_SMA_WK ? dvas_d.sma_wk : dvas_d.sma;
        double dv_r = o->objective == SYNTH_OBJ_SMA_WK ? dvas_r.sma_wk : dvas_r.sma;
        char margin[48];
        if (isinf(e_ref.margin_s))
            snprintf(margin, sizeof margin, "infinite");
        else
            snprintf(margin, sizeof margin, "%.2f ms", e_ref.margin_s * 1e3);
        snprintf(source, sizeof source,
                 "ives-synth %s --method direct --tau-ms %g --objective %s: exact-delay design, linear COBYLA "
                 "from %s, refined with %d simulated evaluations on road seeds 1-4%s; objective %s at tau = %g ms: "
                 "%.4f m/s^2 on seeds 1-4 (case 2: %.4f), %.4f on seeds 5-8 (case 2: %.4f); plant delay "
                 "margin %s",
                 scenario_path ? scenario_path : "(defaults)", o->tau_ms, obj_name, start_names, evals_ref,
                 feasible ? "" : " (no feasible point: constraints not met)", obj_name, o->tau_ms, obj_d, dv_d,
                 obj_r, dv_r, margin);
        struct synth_gains g;
        memset(&g, 0, sizeof g);
        memcpy(g.k, k_ref, sizeof g.k);
        g.gamma = g.eta = g.rho = NAN;
        g.tau_max_s = o->tau_ms * 1e-3;
        if (synth_write_gains(path, name, source, &g, hash, &err) < 0)
            goto out_fail;
        printf("wrote %s\n", path);
    }
    rc = feasible ? 0 : 3;
    synth_direct_bench_free(&bench);
    return rc;
out_fail:
    fprintf(stderr, "ives-synth: %s\n", err.msg);
    synth_direct_bench_free(&bench);
    return 1;
}

struct synth_opts {
    const char *check, *json, *outdir, *method, *tau_ms, *objective;
    const char *starts[SYNTH_MAX_STARTS];
    int n_starts;
    long evals, jobs;
};

static int synth_parse_opt(void *user, int argc, char **argv, int *i, struct ives_err *err)
{
    struct synth_opts *o = user;
    const char *a = argv[*i];
    if (strcmp(a, "--evals") == 0)
        return ives_args_int(argc, argv, i, 0, 10000, &o->evals, err) < 0 ? -1 : 1;
    if (strcmp(a, "--jobs") == 0)
        return ives_args_int(argc, argv, i, 1, SIM_MAX_JOBS, &o->jobs, err) < 0 ? -1 : 1;
    if (strcmp(a, "--start") == 0) {
        if (o->n_starts >= SYNTH_MAX_STARTS)
            return ives_err_set(err, "--start: at most %d start files", SYNTH_MAX_STARTS);
        return ives_args_value(argc, argv, i, &o->starts[o->n_starts++], err) < 0 ? -1 : 1;
    }
    const char **dst = strcmp(a, "--check") == 0     ? &o->check
                     : strcmp(a, "--json") == 0      ? &o->json
                     : strcmp(a, "--out") == 0       ? &o->outdir
                     : strcmp(a, "--method") == 0    ? &o->method
                     : strcmp(a, "--tau-ms") == 0    ? &o->tau_ms
                     : strcmp(a, "--objective") == 0 ? &o->objective
                                                     : NULL;
    if (!dst)
        return 0;
    return ives_args_value(argc, argv, i, dst, err) < 0 ? -1 : 1;
}

int main(int argc, char **argv)
{
    struct synth_opts o = {.evals = -1, .jobs = -1};
    struct ives_args args;
    int rc = ives_args_main(&args, argc, argv, "ives-synth", false, synth_parse_opt, &o, synth_usage);
    if (rc >= 0)
        return rc;
    bool direct = o.method && strcmp(o.method, "direct") == 0;
    double tau_ms = NAN;
    const char *why = NULL;
    bool tau_bad = o.tau_ms && ives_num_parse(o.tau_ms, &tau_ms, &why) < 0;
    bool direct_only = o.tau_ms || o.objective || o.n_starts || o.evals >= 0 || o.jobs >= 0;
    const char *bad = o.method && !direct && strcmp(o.method, "lmi") != 0
                          ? "--method is lmi (the paper's LMIs, the default) or direct"
                    : !o.check && !args.scenario ? "a synthesis needs SCENARIO.ini"
                    : o.json && !o.check         ? "--json goes with --check"
                    : o.outdir && o.check        ? "--out goes with a synthesis, not with --check"
                    : o.method && o.check        ? "--method goes with a synthesis, not with --check"
                    : direct_only && !direct     ? "--tau-ms, --objective, --start, --evals and --jobs go with --method direct"
                    : direct && !o.tau_ms        ? "--method direct needs --tau-ms T, the delay designed for"
                    : direct && (tau_bad || !(tau_ms >= 0.0 && tau_ms <= 1000.0))
                          ? "--tau-ms: expected a delay in ms, 0 to 1000"
                    : o.objective && strcmp(o.objective, "sma") != 0 && strcmp(o.objective, "sma_wk") != 0
                          ? "--objective is sma (RMS body acceleration) or sma_wk (its ISO 2631-1 W_k RMS)"
                                                 : NULL;
    if (bad) {
        fprintf(stderr, "ives-synth: %s\n", bad);
        synth_usage(stderr);
        ives_args_free(&args);
        return 2;
    }
    struct ives_err err;
    struct ives_scenario s;
    const char *scenario = args.scenario;
    if (ives_args_load_scenario(&args, &s, &err) < 0) {
        fprintf(stderr, "ives-synth: %s\n", err.msg);
        return 1;
    }
    /* the outputs are checked before the work, which can take minutes: and
     * none replaces an input, the scenario's files, --check's, --start's */
    struct ives_file_input in[IVES_SCENARIO_INPUTS_MAX + 1 + SYNTH_MAX_STARTS];
    int n_in = ives_scenario_inputs(&s, in, IVES_SCENARIO_INPUTS_MAX);
    if (o.check)
        in[n_in++] = (struct ives_file_input){.path = o.check, .what = "--check gains file"};
    for (int i = 0; i < o.n_starts; i++) {
        in[n_in].path = o.starts[i];
        snprintf(in[n_in++].what, sizeof in[0].what, "--start file %d", i + 1);
    }
    int objective = o.objective && strcmp(o.objective, "sma_wk") == 0 ? SYNTH_OBJ_SMA_WK : SYNTH_OBJ_SMA;
    char direct_file[CONTROLLER_NAME_MAX + 8];
    synth_direct_name(direct_file, sizeof direct_file, objective, tau_ms, ".json");
    const char *lmi_files[] = {"ours-kc.json", "ours-kt.json"}, *direct_files[] = {direct_file};
    const struct ives_report_inputs inputs = {.more = in, .n_more = n_in, .names = direct ? direct_files : lmi_files,
                                              .n_names = direct ? 1 : 2};
    if (ives_report_check_paths(o.json, o.outdir, &inputs, &err) < 0) {
        fprintf(stderr, "ives-synth: %s\n", err.msg);
        ives_scenario_free(&s);
        return 1;
    }
    if (direct) {
        struct synth_direct_opts d = {.tau_ms = tau_ms, .starts = o.starts, .n_starts = o.n_starts,
                                      .objective = objective,
                                      .evals = o.evals >= 0 ? (int)o.evals : SYNTH_DIRECT_EVALS,
                                      .jobs = o.jobs > 0 ? (int)o.jobs : synth_default_jobs()};
        rc = synth_direct_run(&s, &d, o.outdir, scenario);
    } else {
        rc = o.check ? synth_check(&s, o.check, o.json) : synth_run(&s, o.outdir, scenario);
    }
    ives_scenario_free(&s);
    return rc;
}
