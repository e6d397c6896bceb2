/*
 * ives-synth: the controller gains from the project's own solution of the
 * paper's LMIs, and a check of any gains file.
 *
 *   ives-synth SCENARIO.ini [--set section.key=value ...] [--out DIR]
 *       solves eqs. 33-34 (K_c, gamma_c) and eqs. 31-32 over the eta search
 *       (K_t, gamma_t), and writes DIR/ours-kc.json and DIR/ours-kt.json;
 *   ives-synth --check GAINS.json [SCENARIO.ini] [--set ...] [--json FILE]
 *       reports, on eq. 23's design model and on the simulated plant
 *       linearised at the operating point: closed-loop eigenvalues, the exact
 *       delay margin, the H-infinity norm w -> z1, and whether |z2| <= 1 holds
 *       along the scenario (a simulated run of case 4's structure).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "ives_args.h"
#include "ives_clock.h"
#include "ives_err.h"
#include "ives_gains.h"
#include "ives_scenario.h"
#include "loop_analysis.h"
#include "road_model.h"
#include "sim_runner.h"
#include "synth_model.h"
#define SYNTH_F_MIN_HZ 1e-3
#define SYNTH_F_MAX_HZ 5e3

static void synth_usage(FILE *f)
{
    fprintf(f, "usage: ives-synth SCENARIO.ini [--set section.key=value ...] [--out DIR]\n"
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
    cJSON_AddNumberToObject(root, "gamma", g->gamma);
    cJSON_AddNumberToObject(root, "tau_max_ms", g->tau_max_s * 1e3);
    if (!isnan(g->eta))
        cJSON_AddNumberToObject(root, "eta", g->eta);
    cJSON_AddNumberToObject(root, "rho", g->rho);
    cJSON_AddStringToObject(root, "plant_hash", hash);
    cJSON *sol = cJSON_AddObjectToObject(root, "solver");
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
    char tmp[CFG_PATH_MAX + 32];
    int n = snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid());
    int rc = -1;
    if (n < 0 || (size_t)n >= sizeof tmp) {
        ives_err_set(err, "%s: path is too long", path);
        goto out_free_text;
    }
    FILE *fp = fopen(tmp, "w");
    if (!fp) {
        ives_err_set(err, "%s: cannot write", tmp);
        goto out_free_text;
    }
    int bad = fputs(text, fp) < 0 || fputc('\n', fp) < 0;
    bad |= fclose(fp) != 0;
    if (bad || rename(tmp, path) != 0) {
        remove(tmp);
        ives_err_set(err, "%s: cannot write", path);
        goto out_free_text;
    }
    rc = 0;
out_free_text:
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

static int synth_run(const struct ives_scenario *s, const char *outdir, const char *scenario_path)
{
    struct ives_err err;
    struct synth_design d;
    if (synth_design_model(s, &d, &err) < 0) {
        fprintf(stderr, "ives-synth: %s\n", err.msg);
        return 1;
    }
    char hash[IVES_PLANT_HASH_LEN];
    ives_plant_hash(s, hash);
    printf("synthesis model: eq. 23 with the contact linearised at %g m/s: k = %.5g N/m, c = %.5g N*s/m\n",
           s->run.speed_mps, d.k_contact, d.c_contact);
    if (outdir && mkdir(outdir, 0777) != 0 && access(outdir, W_OK) != 0) {
        fprintf(stderr, "ives-synth: %s: cannot create or write\n", outdir);
        return 1;
    }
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
    cJSON *zo = cJSON_AddObjectToObject(root, "z2_along_scenario");
    cJSON_AddNumberToObject(zo, "rs_over_z1max", z2[0]);
    cJSON_AddNumberToObject(zo, "td_over_z2max", z2[1]);
    cJSON_AddNumberToObject(zo, "u_over_umax", z2[2]);
    cJSON_AddBoolToObject(zo, "holds", z2ok);
    char *text = cJSON_Print(root);
    cJSON_Delete(root);
    FILE *fp = text ? fopen(json_path, "w") : NULL;
    int rc = 0;
    if (!fp || fputs(text, fp) < 0 || fputc('\n', fp) < 0) {
        fprintf(stderr, "ives-synth: %s: cannot write\n", json_path);
        rc = 1;
    }
    if (fp && fclose(fp) != 0)
        rc = 1;
    cJSON_free(text);
    return rc;
}

struct synth_opts {
    const char *check, *json, *outdir;
};

static int synth_parse_opt(void *user, int argc, char **argv, int *i, struct ives_err *err)
{
    struct synth_opts *o = user;
    const char *a = argv[*i];
    const char **dst = strcmp(a, "--check") == 0 ? &o->check
                     : strcmp(a, "--json") == 0  ? &o->json
                     : strcmp(a, "--out") == 0   ? &o->outdir
                                                 : NULL;
    if (!dst)
        return 0;
    return ives_args_value(argc, argv, i, dst, err) < 0 ? -1 : 1;
}

int main(int argc, char **argv)
{
    struct synth_opts o = {0};
    struct ives_args args;
    int rc = ives_args_main(&args, argc, argv, "ives-synth", false, synth_parse_opt, &o, synth_usage);
    if (rc >= 0)
        return rc;
    const char *bad = !o.check && !args.scenario ? "a synthesis needs SCENARIO.ini"
                    : o.json && !o.check         ? "--json goes with --check"
                    : o.outdir && o.check        ? "--out goes with a synthesis, not with --check"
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
    rc = o.check ? synth_check(&s, o.check, o.json) : synth_run(&s, o.outdir, scenario);
    ives_scenario_free(&s);
    return rc;
}
