/*
 * ives-sweep-report: the latency stress experiment's table (deploy/ives-lab
 * sweep). Reads the results JSON of N repeats of the same real-time runs
 * (ives-recorder --json), and for each run point (case, controller, injected
 * delay) prints the mean and standard deviation over the repeats of the RMS
 * SMA, its ISO 2631-1 W_k RMS, ECC, RS and TD, the measured tau_real (p50 and p99, their means) and
 * the deadline misses (all repeats), and names a point whose plant ran
 * passive for part of a repeat (a controller outage). Writes the same as JSON, and a gnuplot
 * PNG of RMS SMA against the measured tau_real, one line per controller,
 * with the standard deviation as error bars. Units: m/s^2, m, ms.
 *
 *   ives-sweep-report RESULTS.json... [--json FILE] [--out DIR]
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "ives_err.h"
#include "ives_file.h"
#include "ives_report.h"

#define SWEEP_MAX_POINTS 256
#define SWEEP_MAX_FILES 64
#define SWEEP_FILE_MAX (64 * 1024 * 1024)

enum { Q_SMA, Q_SMA_WK, Q_ECC, Q_RS, Q_TD, Q_TAU50, Q_TAU99, NQ };
#define SWEEP_NRMS 5
static const char *const sweep_rms_keys[SWEEP_NRMS] = {"sma", "sma_wk", "ecc", "rs", "td"};

struct sweep_point {
    int case_no;
    char controller[128];
    double tau_ms;
    int n;                         /* repeats that have it */
    double sum[NQ], sumsq[NQ];
    double misses;
    double passive_s;              /* run passive (controller outages), over all its repeats, s */
};

struct sweep {
    struct sweep_point p[SWEEP_MAX_POINTS];
    int n;
    int files;
};

static void sweep_usage(FILE *f)
{
    fprintf(f, "usage: ives-sweep-report RESULTS.json... [--json FILE] [--out DIR]\n");
}

static char *sweep_read(const char *path, struct ives_err *err)
{
    char *text = NULL;
    size_t len = 0;
    if (ives_file_read_input(path, "results file", SWEEP_FILE_MAX, &text, &len, err) < 0)
        return NULL;
    return text;
}

/* A finite number at key of o, or an error naming the file and the path. */
static int sweep_number(const cJSON *o, const char *key, const char *path, int run, double *v, struct ives_err *err)
{
    const cJSON *x = cJSON_GetObjectItemCaseSensitive(o, key);
    if (!cJSON_IsNumber(x) || !isfinite(x->valuedouble))
        return ives_err_set(err, "%s: runs[%d]: key '%s' is missing or not a finite number", path, run, key);
    *v = x->valuedouble;
    return 0;
}

static struct sweep_point *sweep_find(struct sweep *w, int case_no, const char *controller, double tau)
{
    for (int i = 0; i < w->n; i++)
        if (w->p[i].case_no == case_no && w->p[i].tau_ms == tau && strcmp(w->p[i].controller, controller) == 0)
            return &w->p[i];
    if (w->n >= SWEEP_MAX_POINTS)
        return NULL;
    struct sweep_point *p = &w->p[w->n++];
    memset(p, 0, sizeof *p);
    p->case_no = case_no;
    snprintf(p->controller, sizeof p->controller, "%s", controller);
    p->tau_ms = tau;
    return p;
}

static int sweep_add_file(struct sweep *w, const char *path, struct ives_err *err)
{
    char *text = sweep_read(path, err);
    if (!text)
        return -1;
    int rc = -1;
    cJSON *root = cJSON_Parse(text);
    const cJSON *runs = root ? cJSON_GetObjectItemCaseSensitive(root, "runs") : NULL;
    if (!cJSON_IsArray(runs)) {
        ives_err_set(err, "%s: not a results JSON (no 'runs' array)", path);
        goto out_free;
    }
    int i = 0;
    const cJSON *r;
    cJSON_ArrayForEach(r, runs) {
        double case_no = 0.0, tau = 0.0, v[NQ] = {0};
        const cJSON *ctl = cJSON_GetObjectItemCaseSensitive(r, "controller");
        const cJSON *rms = cJSON_GetObjectItemCaseSensitive(r, "rms");
        const cJSON *rt = cJSON_GetObjectItemCaseSensitive(r, "realtime");
        const cJSON *tau_o = rt ? cJSON_GetObjectItemCaseSensitive(rt, "tau_ms") : NULL;
        if (!cJSON_IsString(ctl) || !cJSON_IsObject(rms) || !cJSON_IsObject(tau_o)) {
            ives_err_set(err, "%s: runs[%d]: no controller, rms or realtime.tau_ms: a real-time run is needed", path, i);
            goto out_free;
        }
        if (sweep_number(r, "case", path, i, &case_no, err) < 0 || sweep_number(r, "tau_ms", path, i, &tau, err) < 0)
            goto out_free;
        for (int q = 0; q < SWEEP_NRMS; q++)
            if (sweep_number(rms, sweep_rms_keys[q], path, i, &v[q], err) < 0)
                goto out_free;
        if (sweep_number(tau_o, "p50", path, i, &v[Q_TAU50], err) < 0 ||
            sweep_number(tau_o, "p99", path, i, &v[Q_TAU99], err) < 0)
            goto out_free;
        double misses = 0.0;
        const cJSON *svc = cJSON_GetObjectItemCaseSensitive(rt, "services"), *s;
        cJSON_ArrayForEach(s, svc) {
            double m = 0.0;
            if (sweep_number(s, "deadline_misses", path, i, &m, err) < 0)
                goto out_free;
            misses += m;
        }
        /* a repeat whose plant ran passive for part of it (optional: older files have none) */
        const cJSON *og = cJSON_GetObjectItemCaseSensitive(rt, "outages");
        const cJSON *ps = og ? cJSON_GetObjectItemCaseSensitive(og, "passive_s") : NULL;
        double passive = cJSON_IsNumber(ps) ? ps->valuedouble : 0.0;
        struct sweep_point *p = sweep_find(w, (int)case_no, ctl->valuestring, tau);
        if (!p) {
            ives_err_set(err, "%s: more than %d run points", path, SWEEP_MAX_POINTS);
            goto out_free;
        }
        p->n++;
        for (int q = 0; q < NQ; q++) {
            p->sum[q] += v[q];
            p->sumsq[q] += v[q] * v[q];
        }
        p->misses += misses;
        p->passive_s += passive;
        i++;
    }
    w->files++;
    rc = 0;
out_free:
    cJSON_Delete(root);
    free(text);
    return rc;
}

static double sweep_mean(const struct sweep_point *p, int q)
{
    return p->sum[q] / p->n;
}

/* The sample standard deviation over the repeats (0 for one). */
static double sweep_sd(const struct sweep_point *p, int q)
{
    if (p->n < 2)
        return 0.0;
    double m = sweep_mean(p, q), var = (p->sumsq[q] - p->n * m * m) / (p->n - 1);
    return var > 0.0 ? sqrt(var) : 0.0;
}

static void sweep_print(const struct sweep *w, FILE *out)
{
    fprintf(out, "Latency sweep: %d repeat%s in real time, injected delay on the control link "
            "(Table 3 with measured latency); mean +- sd over the repeats\n", w->files, w->files == 1 ? "" : "s");
    fprintf(out, "%-4s %-14s %7s | %-17s | %-17s | %-17s | %-17s | %-17s | %-15s | %s\n", "case", "controller",
            "tau ms", "SMA (m/s^2)", "SMA W_k (m/s^2)", "ECC (1e-5 m)", "RS (1e-3 m)", "TD (1e-4 m)",
            "tau_real p50 p99", "misses");
    const double scale[SWEEP_NRMS] = {1.0, 1.0, 1e5, 1e3, 1e4};
    for (int i = 0; i < w->n; i++) {
        const struct sweep_point *p = &w->p[i];
        fprintf(out, "%-4d %-14s %7g |", p->case_no, p->controller, p->tau_ms);
        for (int q = 0; q < SWEEP_NRMS; q++)
            fprintf(out, " %7.4f +- %-6.4f |", sweep_mean(p, q) * scale[q], sweep_sd(p, q) * scale[q]);
        fprintf(out, " %6.2f %8.2f | %.0f\n", sweep_mean(p, Q_TAU50), sweep_mean(p, Q_TAU99), p->misses);
    }
    for (int i = 0; i < w->n; i++)
        if (w->p[i].passive_s > 0.0)
            fprintf(out, "PASSIVE: case %d, %s at %g ms ran passive (u = 0, its controller silent) for %.3f s over "
                    "its repeats: its means are not its controller's alone\n", w->p[i].case_no, w->p[i].controller,
                    w->p[i].tau_ms, w->p[i].passive_s);
}

/* The sweep's JSON, staged beside path (ives_file.h) until the rest is written. */
static int sweep_json(const struct sweep *w, const char *path, struct ives_file_staged *f, struct ives_err *err)
{
    cJSON *root = cJSON_CreateObject();
    cJSON *s = root ? cJSON_AddObjectToObject(root, "sweep") : NULL;
    cJSON *pts = s ? cJSON_AddArrayToObject(s, "points") : NULL;
    if (!pts) {
        cJSON_Delete(root);
        return ives_err_set(err, "%s: out of memory", path);
    }
    cJSON_AddNumberToObject(s, "repeats", w->files);
    for (int i = 0; i < w->n; i++) {
        const struct sweep_point *p = &w->p[i];
        cJSON *o = cJSON_CreateObject();
        if (!o)
            break;
        cJSON_AddItemToArray(pts, o);
        cJSON_AddNumberToObject(o, "case", p->case_no);
        cJSON_AddStringToObject(o, "controller", p->controller);
        cJSON_AddNumberToObject(o, "tau_ms", p->tau_ms);
        cJSON_AddNumberToObject(o, "runs", p->n);
        cJSON *rms = cJSON_AddObjectToObject(o, "rms");
        for (int q = 0; q < SWEEP_NRMS && rms; q++) {
            cJSON *x = cJSON_AddObjectToObject(rms, sweep_rms_keys[q]);
            cJSON_AddNumberToObject(x, "mean", sweep_mean(p, q));
            cJSON_AddNumberToObject(x, "sd", sweep_sd(p, q));
        }
        cJSON *t = cJSON_AddObjectToObject(o, "tau_real_ms");
        cJSON_AddNumberToObject(t, "p50", sweep_mean(p, Q_TAU50));
        cJSON_AddNumberToObject(t, "p99", sweep_mean(p, Q_TAU99));
        cJSON_AddNumberToObject(o, "deadline_misses", p->misses);
        cJSON_AddNumberToObject(o, "passive_s", p->passive_s);
    }
    char *text = cJSON_Print(root);
    cJSON_Delete(root);
    int rc = text ? ives_file_stage(f, path, "--json", text, err) : ives_err_set(err, "%s: out of memory", path);
    cJSON_free(text);
    return rc;
}

/* sweep.csv (one block per controller) and sweep.png by gnuplot, in dir. */
static int sweep_plot(const struct sweep *w, const char *dir, struct ives_err *err)
{
    char csv[4096], gp[4096];
    snprintf(csv, sizeof csv, "%s/sweep.csv", dir);
    snprintf(gp, sizeof gp, "%s/sweep.gp", dir);
    FILE *fc = fopen(csv, "w");
    if (!fc)
        return ives_err_set(err, "%s: cannot write: %s", csv, strerror(errno));
    FILE *fg = fopen(gp, "w");
    if (!fg) {
        ives_err_set(err, "%s: cannot write: %s", gp, strerror(errno));
        fclose(fc);
        return -1;
    }
    fprintf(fg, "set terminal pngcairo size 1000,600 font 'Sans,10'\nset output 'sweep.png'\n"
                "set termoption noenhanced\nset datafile separator ','\nset grid\nset key top left\n"
                "set title 'RMS SMA against the measured loop delay (real time, %d repeats)'\n"
                "set xlabel 'tau_real p50, measured (ms)'\nset ylabel 'RMS SMA (m/s^2)'\nplot ", w->files);
    int blocks = 0;
    for (int i = 0; i < w->n; i++) {
        bool first = true;
        for (int j = 0; j < i; j++)
            first &= strcmp(w->p[j].controller, w->p[i].controller) != 0 || w->p[j].case_no != w->p[i].case_no;
        if (!first)
            continue;
        fprintf(fc, "# case %d %s\n", w->p[i].case_no, w->p[i].controller);
        for (int j = i; j < w->n; j++)
            if (strcmp(w->p[j].controller, w->p[i].controller) == 0 && w->p[j].case_no == w->p[i].case_no)
                fprintf(fc, "%.6f,%.9g,%.9g,%g\n", sweep_mean(&w->p[j], Q_TAU50), sweep_mean(&w->p[j], Q_SMA),
                        sweep_sd(&w->p[j], Q_SMA), w->p[j].tau_ms);
        fprintf(fc, "\n\n");
        fprintf(fg, "%s'sweep.csv' index %d using 1:2:3 with yerrorlines title 'case %d, %s'", blocks ? ", " : "",
                blocks, w->p[i].case_no, w->p[i].controller);
        blocks++;
    }
    fprintf(fg, "\nunset output\n");
    int bad = ives_file_close_stream(fc, csv, err) < 0;
    if (ives_file_close_stream(fg, gp, bad ? NULL : err) < 0 || bad)
        return -1;
    return ives_report_gnuplot(dir, "sweep.gp", err);
}

int main(int argc, char **argv)
{
    const char *json = NULL, *outdir = NULL, *files[SWEEP_MAX_FILES];
    int n_files = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
            sweep_usage(stdout);
            return 0;
        }
        if ((strcmp(argv[i], "--json") == 0 || strcmp(argv[i], "--out") == 0) && i + 1 < argc) {
            *(strcmp(argv[i], "--json") == 0 ? &json : &outdir) = argv[i + 1];
            i++;
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "ives-sweep-report: unknown option %s (or it needs a value)\n", argv[i]);
            sweep_usage(stderr);
            return 2;
        } else if (n_files < SWEEP_MAX_FILES) {
            files[n_files++] = argv[i];
        } else {
            fprintf(stderr, "ives-sweep-report: more than %d results files\n", SWEEP_MAX_FILES);
            return 2;
        }
    }
    if (n_files == 0) {
        sweep_usage(stderr);
        return 2;
    }
    struct ives_err err = {{0}, 0};
    struct sweep *w = calloc(1, sizeof *w);
    if (!w) {
        fprintf(stderr, "ives-sweep-report: out of memory\n");
        return 1;
    }
    int rc = 1;
    struct ives_report_out out = {.staging = ""};
    struct ives_file_staged jf = {.tmp = ""};
    /* its outputs replace none of the results files it reads */
    static const char *const names[] = {"sweep.csv", "sweep.gp", "sweep.png"};
    struct ives_file_input in[SWEEP_MAX_FILES];
    for (int i = 0; i < n_files; i++) {
        in[i].path = files[i];
        snprintf(in[i].what, sizeof in[i].what, "results file %d", i + 1);
    }
    const struct ives_report_inputs inputs = {.more = in, .n_more = n_files, .names = names,
                                              .n_names = (int)(sizeof names / sizeof names[0])};
    if (ives_report_check_paths(json, outdir, &inputs, &err) < 0)
        goto out_error;
    for (int i = 0; i < n_files; i++)
        if (sweep_add_file(w, files[i], &err) < 0)
            goto out_error;
    /* nothing is put into place until every file is written */
    if (ives_report_out_begin(&out, outdir, &err) < 0 ||
        (outdir && sweep_plot(w, ives_report_out_staging(&out), &err) < 0))
        goto out_error;
    if (json && sweep_json(w, json, &jf, &err) < 0)
        goto out_error;
    if (ives_report_commit(&out, &jf, &err) < 0)
        goto out_error;
    sweep_print(w, stdout);
    rc = 0;
    goto out_free;
out_error:
    fprintf(stderr, "ives-sweep-report: %s\n", err.msg);
    ives_file_discard(&jf);
    ives_report_out_abort(&out);
out_free:
    free(w);
    return rc;
}
