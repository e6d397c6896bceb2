/*
 * ives_report: the printed tables (Table 2, Table 3, Fig. 9), the results JSON,
 * CSV time series, FFTW amplitude spectra and gnuplot figures of a set of runs.
 * Units in files are SI (m/s^2, m, N); the printed tables use the paper's
 * scaling (ECC in 1e-5 m, RS in 1e-3 m, TD in 1e-4 m).
 */
#include "ives_report.h"

#include "ives_file.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cjson/cJSON.h>
#include <fftw3.h>

/* dir/stem suffix into buf; fails when it does not fit. */
static int join_path(char *buf, size_t len, const char *dir, const char *stem, const char *suffix,
                     struct ives_err *err)
{
    int n = snprintf(buf, len, "%s/%s%s", dir, stem, suffix);
    if (n < 0 || (size_t)n >= len)
        return ives_err_set(err, "%s/%s%s: path is too long", dir, stem, suffix);
    return 0;
}

static const struct ives_run_result *find_run(const struct ives_run_result *runs, int n,
                                             int case_no, double tau_ms, int uemf)
{
    for (int i = 0; i < n; i++)
        if (runs[i].spec.case_no == case_no && runs[i].spec.tau_ms == tau_ms &&
            (uemf < 0 || (int)runs[i].spec.uemf == uemf))
            return &runs[i];
    return NULL;
}

static void fmt_change(char *buf, size_t len, double x, double ref, const char *down, const char *up)
{
    if (!(ref > 0.0)) {
        snprintf(buf, len, "-");
        return;
    }
    double pct = 100.0 * (x - ref) / ref;
    snprintf(buf, len, "%s%.1f%%", pct <= 0 ? down : up, fabs(pct));
}

/* A real-time run's passive outages in words: "1.003 s to the end",
 * "0.200-0.250 s, 3 more, 1.003 s to the end", ...; "" for none. */
static void report_outage_windows(const struct ives_rt_result *rt, char *buf, size_t len)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < rt->n_windows; i++) {
        const struct ives_rt_outage *w = &rt->window[i];
        const char *sep = i ? ", " : "";
        int n = 0;
        /* the outages not kept came before the latest, the last kept */
        if (i == rt->n_windows - 1 && rt->outages > (uint32_t)rt->n_windows)
            n = snprintf(buf + used, len - used, "%s%u more", sep, (unsigned)(rt->outages - (uint32_t)rt->n_windows));
        if (n >= 0 && (size_t)n < len - used) {
            used += (size_t)n;
            sep = used ? ", " : "";
            n = w->end_s < 0 ? snprintf(buf + used, len - used, "%s%.3f s to the end", sep, w->start_s)
                             : snprintf(buf + used, len - used, "%s%.3f-%.3f s", sep, w->start_s, w->end_s);
        }
        if (n < 0 || (size_t)n >= len - used) {
            if (len > 4)
                snprintf(buf + len - 4, 4, "...");
            return;
        }
        used += (size_t)n;
    }
}

/* Whether a run ran passive for part of it (real time, the controller silent). */
static bool report_passive(const struct ives_run_result *r)
{
    return r->rt && r->rt->outages > 0;
}

void ives_report_outages(FILE *out, const struct ives_scenario *s, const struct ives_run_result *runs, int n_runs)
{
    /* what makes a real-time run untrusted comes first of all */
    bool untrusted = false;
    for (int i = 0; i < n_runs; i++) {
        const struct ives_run_result *r = &runs[i];
        if (!r->rt)
            continue;
        /* the longest first, then the others in the table's order */
        const int longest = ives_rt_longest_outage(r->rt);
        for (int j = -1; longest >= 0 && j < r->rt->n_uses; j++) {
            int k = j < 0 ? longest : j;
            const struct ives_rt_use *u = &r->rt->use[k];
            if ((j >= 0 && k == longest) || !u->physics || !u->outages)
                continue;
            fprintf(out, "PHYSICS OUTAGE, run %d (case %d, %s, tau %g ms): %s (%s -> %s) stale from t = %.3f s "
                    "for %.3f s (the longest); %u outage%s, %.3f s in all\n", i + 1, r->spec.case_no, r->controller,
                    r->spec.tau_ms, u->topic, u->publisher, u->consumer, u->outage_start_s, u->outage_s,
                    (unsigned)u->outages, u->outages == 1 ? "" : "s", u->outage_total_s);
            untrusted = true;
        }
        for (int k = 0; k < r->rt->n_services; k++) {
            const struct ives_rt_service *v = &r->rt->service[k];
            if (ives_rt_kept_time(s, v))
                continue;
            double pct = ives_rt_miss_pct(v);
            fprintf(out, "REAL TIME NOT KEPT, run %d (case %d, %s, tau %g ms): the %s missed %.2f %% of its periods "
                    "(%llu of %llu; realtime.max_miss_pct = %g)\n", i + 1, r->spec.case_no, r->controller,
                    r->spec.tau_ms, v->name, pct, (unsigned long long)(v->misses + v->skipped),
                    (unsigned long long)(v->slots + v->skipped), s->realtime.max_miss_pct);
            untrusted = true;
        }
    }
    if (untrusted)
        fprintf(out, "(these runs' physics did not run as one car in real time: their results are not trusted)\n\n");
    bool any = false;
    for (int i = 0; i < n_runs; i++) {
        const struct ives_run_result *r = &runs[i];
        if (!report_passive(r))
            continue;
        char w[512];
        report_outage_windows(r->rt, w, sizeof w);
        fprintf(out, "CONTROLLER OUTAGE, run %d (case %d, %s, tau %g ms): passive (u = 0) for %.3f s of %.2f s: %s%s\n",
                i + 1, r->spec.case_no, r->controller, r->spec.tau_ms, r->rt->passive_s, r->rt->duration_s, w,
                r->rt->controller_lost ? "; the controller was lost" : "");
        any = true;
    }
    if (any)
        fprintf(out, "(the plant ran these runs passive, u = 0, for the time given, without fresh commands: their "
                "RMS values are not their controllers' alone)\n\n");
}

/* The mark of a table row whose run ran passive for part of it. */
static void report_row_end(FILE *out, const struct ives_run_result *x)
{
    if (report_passive(x))
        fprintf(out, "  PASSIVE %.3f s", x->rt->passive_s);
    fprintf(out, "\n");
}

void ives_report_tables(FILE *out, const struct ives_scenario *s,
                        const struct ives_run_result *runs, int n_runs)
{
    const struct ives_run_params *r = &s->run;
    fprintf(out, "Scenario %s: ISO 8608 road, %.1f m/s, %.2f s, RMS over %.2f-%.2f s, exchange step %d us\n\n",
            r->name, r->speed_mps, r->duration_s, r->rms_start_s, r->rms_end_s, r->exchange_us);

    /* Table 2 */
    if (s->tables.table2_cases.count > 0) {
        const struct ives_run_result *ref = find_run(runs, n_runs, 1, 0.0, r->uemf);
        fprintf(out, "Table 2. RMS values and decrement against case 1\n");
        fprintf(out, "%-5s %-9s %-14s %6s | %-18s | %-18s | %-18s | %-18s | %-18s | %8s\n", "case", "structure",
                "controller", "tau_ms", "SMA (m/s^2)", "SMA W_k (m/s^2)", "ECC (1e-5 m)", "RS (1e-3 m)",
                "TD (1e-4 m)", "max|u| N");
        for (int i = 0; i < s->tables.table2_cases.count; i++) {
            int c = s->tables.table2_cases.v[i];
            double tau = s->cases[c - 1].structure == PLANT_ASS_DVAS ? s->controller.tau_ms : 0.0;
            const struct ives_run_result *x = find_run(runs, n_runs, c, tau, r->uemf);
            if (!x)
                continue;
            char d[5][24];
            fmt_change(d[0], sizeof d[0], x->rms.sma, ref ? ref->rms.sma : 0, "v", "^");
            fmt_change(d[1], sizeof d[1], x->rms.sma_wk, ref ? ref->rms.sma_wk : 0, "v", "^");
            fmt_change(d[2], sizeof d[2], x->rms.ecc, ref ? ref->rms.ecc : 0, "v", "^");
            fmt_change(d[3], sizeof d[3], x->rms.rs, ref ? ref->rms.rs : 0, "v", "^");
            fmt_change(d[4], sizeof d[4], x->rms.td, ref ? ref->rms.td : 0, "v", "^");
            if (c == 1)
                for (int k = 0; k < 5; k++)
                    snprintf(d[k], sizeof d[k], "-");
            fprintf(out, "%-5d %-9s %-14s %6g | %8.4f %-9s | %8.4f %-9s | %8.4f %-9s | %8.4f %-9s | %8.4f %-9s | %8.1f",
                    c, ives_structure_name(x->spec.structure), x->controller, x->spec.tau_ms, x->rms.sma, d[0],
                    x->rms.sma_wk, d[1], x->rms.ecc * 1e5, d[2], x->rms.rs * 1e3, d[3], x->rms.td * 1e4, d[4],
                    x->u_max_abs);
            report_row_end(out, x);
        }
        fprintf(out, "(v = decrement, ^ = increment against case 1)\n\n");
    }

    /* Table 3; and, when case 2 is the passive DVAS, each run against it */
    if (s->tables.table3_cases.count > 0 && s->tables.table3_tau_ms.count > 0) {
        const struct ives_run_result *dvas = find_run(runs, n_runs, 2, 0.0, r->uemf);
        if (dvas && dvas->spec.structure != PLANT_DVAS)
            dvas = NULL;
        fprintf(out, "Table 3. RMS values with an extra loop delay, deterioration against the first delay%s\n",
                dvas ? "; SMA against case 2 (passive DVAS)" : "");
        fprintf(out, "%-5s %-14s %6s | %-18s | %-18s | %-18s | %8s%s\n", "case", "controller", "tau_ms",
                "SMA (m/s^2)", "SMA W_k (m/s^2)", "ECC (1e-5 m)", "max|u| N", dvas ? " | SMA vs case 2" : "");
        for (int i = 0; i < s->tables.table3_cases.count; i++) {
            int c = s->tables.table3_cases.v[i];
            const struct ives_run_result *base =
                find_run(runs, n_runs, c, s->tables.table3_tau_ms.v[0], r->uemf);
            for (int j = 0; j < s->tables.table3_tau_ms.count; j++) {
                const struct ives_run_result *x =
                    find_run(runs, n_runs, c, s->tables.table3_tau_ms.v[j], r->uemf);
                if (!x || !base)
                    continue;
                char d0[24], d1[24], d2[24], d3[24];
                fmt_change(d0, sizeof d0, x->rms.sma, base->rms.sma, "v", "^");
                fmt_change(d1, sizeof d1, x->rms.sma_wk, base->rms.sma_wk, "v", "^");
                fmt_change(d2, sizeof d2, x->rms.ecc, base->rms.ecc, "v", "^");
                if (j == 0) {
                    snprintf(d0, sizeof d0, "-");
                    snprintf(d1, sizeof d1, "-");
                    snprintf(d2, sizeof d2, "-");
                }
                fprintf(out, "%-5d %-14s %6g | %8.4f %-9s | %8.4f %-9s | %8.4f %-9s | %8.1f", c, x->controller,
                        x->spec.tau_ms, x->rms.sma, d0, x->rms.sma_wk, d1, x->rms.ecc * 1e5, d2, x->u_max_abs);
                if (dvas) {
                    fmt_change(d3, sizeof d3, x->rms.sma, dvas->rms.sma, "v", "^");
                    fprintf(out, " | %s", d3);
                }
                report_row_end(out, x);
            }
        }
        fprintf(out, "\n");
    }

    /* Fig. 9 */
    if (s->tables.fig9_case > 0) {
        int c = s->tables.fig9_case;
        double tau = s->cases[c - 1].structure == PLANT_ASS_DVAS ? s->controller.tau_ms : 0.0;
        const struct ives_run_result *on = find_run(runs, n_runs, c, tau, 1);
        const struct ives_run_result *off = find_run(runs, n_runs, c, tau, 0);
        if (on && off) {
            char d0[24], d1[24];
            fmt_change(d0, sizeof d0, on->rms.sma, off->rms.sma, "v", "^");
            fmt_change(d1, sizeof d1, on->rms.ecc, off->rms.ecc, "v", "^");
            fprintf(out, "Fig. 9 comparison (case %d, %s): RMS with and without the UEMF\n", c,
                    ives_structure_name(on->spec.structure));
            fprintf(out, "%-10s | %-12s | %-12s\n", "UEMF", "SMA (m/s^2)", "ECC (1e-5 m)");
            fprintf(out, "%-10s | %12.4f | %12.4f\n", "off", off->rms.sma, off->rms.ecc * 1e5);
            fprintf(out, "%-10s | %12.4f | %12.4f\n", "on", on->rms.sma, on->rms.ecc * 1e5);
            fprintf(out, "%-10s | %12s | %12s\n\n", "on vs off", d0, d1);
        }
    }

    /* what the plant applied: a command beyond the limit is clamped there too */
    bool controlled = false;
    for (int i = 0; i < n_runs; i++)
        controlled |= runs[i].spec.structure == PLANT_ASS_DVAS;
    if (controlled) {
        fprintf(out, "Commands at the plant, clamped to u_max = %g N\n", s->controller.u_max_n);
        fprintf(out, "%-5s %-14s %6s %-4s | %10s | %10s\n", "case", "controller", "tau_ms", "UEMF", "applied",
                "clamped");
        for (int i = 0; i < n_runs; i++) {
            const struct ives_run_result *x = &runs[i];
            if (x->spec.structure != PLANT_ASS_DVAS)
                continue;
            fprintf(out, "%-5d %-14s %6g %-4s | %10llu | %10llu\n", x->spec.case_no, x->controller, x->spec.tau_ms,
                    x->spec.uemf ? "on" : "off", (unsigned long long)x->commands_applied,
                    (unsigned long long)x->commands_clamped);
        }
        fprintf(out, "\n");
    }
}

static void report_json_ms(cJSON *parent, const char *key, const struct ives_hist *h, bool min, bool p90)
{
    cJSON *o = cJSON_AddObjectToObject(parent, key);
    if (!o)
        return;
    if (min)
        cJSON_AddNumberToObject(o, "min", h->min_ns * 1e-6);
    cJSON_AddNumberToObject(o, "p50", ives_hist_quantile(h, 0.5) * 1e-6);
    if (p90)
        cJSON_AddNumberToObject(o, "p90", ives_hist_quantile(h, 0.9) * 1e-6);
    cJSON_AddNumberToObject(o, "p99", ives_hist_quantile(h, 0.99) * 1e-6);
    cJSON_AddNumberToObject(o, "max", h->max_ns * 1e-6);
    cJSON_AddNumberToObject(o, "count", (double)h->count);
}

/* A new object in array, naming a link's use: topic, publisher, consumer. */
static cJSON *report_json_use(cJSON *array, const struct ives_rt_use *u)
{
    cJSON *x = cJSON_CreateObject();
    if (!x)
        return NULL;
    cJSON_AddItemToArray(array, x);
    cJSON_AddStringToObject(x, "topic", u->topic);
    cJSON_AddStringToObject(x, "publisher", u->publisher);
    cJSON_AddStringToObject(x, "consumer", u->consumer);
    return x;
}

/* The "realtime" object of a run: tau_ms, and per topic and service. */
static void report_json_realtime(cJSON *run, const struct ives_rt_result *rt)
{
    cJSON *o = cJSON_AddObjectToObject(run, "realtime");
    if (!o)
        return;
    cJSON_AddNumberToObject(o, "duration_s", rt->duration_s);
    cJSON_AddNumberToObject(o, "injected_control_ms", rt->injected_control_ms);
    report_json_ms(o, "tau_ms", &rt->tau, true, false);
    if (rt->tau_sched.count)
        report_json_ms(o, "tau_sched_ms", &rt->tau_sched, true, false);
    cJSON *topics = cJSON_AddObjectToObject(o, "topics");
    for (int k = 0; k < IVES_NLINKS && topics; k++) {
        const struct ives_rt_link *l = &rt->link[k];
        cJSON *t = cJSON_AddObjectToObject(topics, l->name);
        if (!t)
            continue;
        report_json_ms(t, "latency_ms", &l->release, false, true);
        report_json_ms(t, "dds_latency_ms", &l->arrival, false, false);
        cJSON_AddNumberToObject(t, "lost", (double)l->lost);
        cJSON_AddNumberToObject(t, "injected_lost", (double)l->injected_lost);
        cJSON_AddNumberToObject(t, "stale", (double)l->stale);
        cJSON_AddNumberToObject(t, "reordered", (double)l->reordered);
        cJSON_AddNumberToObject(t, "deadline_misses", (double)l->deadline_misses);
        cJSON_AddNumberToObject(t, "rate_hz", rt->duration_s > 0 ? l->published / rt->duration_s : 0.0);
        cJSON_AddNumberToObject(t, "published", (double)l->published);
        cJSON_AddNumberToObject(t, "consumers", l->consumers);
        cJSON_AddNumberToObject(t, "recorder_lost", (double)l->recorder_lost);
    }
    cJSON *og = cJSON_AddObjectToObject(o, "outages");
    if (og) {
        cJSON_AddNumberToObject(og, "count", rt->outages);
        cJSON_AddNumberToObject(og, "passive_s", rt->passive_s);
        cJSON_AddBoolToObject(og, "controller_lost", rt->controller_lost);
        cJSON *wins = cJSON_AddArrayToObject(og, "windows");
        for (int i = 0; i < rt->n_windows && wins; i++) {
            cJSON *w = cJSON_CreateObject();
            if (!w)
                break;
            cJSON_AddItemToArray(wins, w);
            cJSON_AddNumberToObject(w, "start_s", rt->window[i].start_s);
            if (rt->window[i].end_s < 0)
                cJSON_AddNullToObject(w, "end_s"); /* to the run's end */
            else
                cJSON_AddNumberToObject(w, "end_s", rt->window[i].end_s);
        }
    }
    cJSON_AddNumberToObject(o, "commands_stale", (double)rt->commands_stale);
    /* a run written as results had none (it would not be trusted): the
     * array says that they were looked for */
    cJSON *po = cJSON_AddArrayToObject(o, "physics_outages");
    cJSON *uses = cJSON_AddArrayToObject(o, "uses");
    for (int i = 0; i < rt->n_uses && uses && po; i++) {
        const struct ives_rt_use *u = &rt->use[i];
        cJSON *x = report_json_use(uses, u);
        if (!x)
            break;
        cJSON_AddBoolToObject(x, "physics", u->physics);
        cJSON_AddNumberToObject(x, "stale", (double)u->stale);
        if (!u->outages)
            continue;
        cJSON *w = report_json_use(po, u);
        if (!w)
            break;
        cJSON_AddNumberToObject(w, "count", u->outages);
        cJSON_AddNumberToObject(w, "longest_start_s", u->outage_start_s);
        cJSON_AddNumberToObject(w, "longest_s", u->outage_s);
        cJSON_AddNumberToObject(w, "total_s", u->outage_total_s);
    }
    cJSON *clk = cJSON_AddObjectToObject(o, "clocks");
    for (int i = 0; i < rt->n_clocks && clk; i++) {
        const struct ives_rt_clock *q = &rt->clock[i];
        cJSON *x = cJSON_AddObjectToObject(clk, q->name);
        if (!x)
            continue;
        cJSON_AddBoolToObject(x, "reference", q->reference);
        cJSON_AddNumberToObject(x, "offset_ms", q->offset_ms);
        cJSON_AddNumberToObject(x, "uncertainty_ms", q->uncertainty_ms);
        cJSON_AddNumberToObject(x, "checks", q->probes);
        cJSON_AddNumberToObject(x, "drift_ms", q->drift_ms);
    }
    cJSON_AddBoolToObject(o, "latency_corrected", !rt->clocks_uncertain);
    cJSON *svc = cJSON_AddObjectToObject(o, "services");
    for (int i = 0; i < rt->n_services && svc; i++) {
        const struct ives_rt_service *v = &rt->service[i];
        cJSON *x = cJSON_AddObjectToObject(svc, v->name);
        if (!x)
            continue;
        cJSON_AddNumberToObject(x, "periods", (double)v->slots);
        cJSON_AddNumberToObject(x, "deadline_misses", (double)v->misses);
        cJSON_AddNumberToObject(x, "skipped", (double)v->skipped);
        cJSON_AddNumberToObject(x, "missed_pct", ives_rt_miss_pct(v));
        cJSON_AddNumberToObject(x, "overrun_max_ms", v->overrun_max_ns * 1e-6);
        report_json_ms(x, "wake_ms", &v->wake, false, false);
        cJSON_AddStringToObject(x, "scheduling", v->sched);
    }
}

/* The periods a run's services missed (overran or skipped), each as a
 * share of its periods, in words; and in all. */
static uint64_t report_rt_misses(const struct ives_rt_result *rt, char *who, size_t len)
{
    uint64_t n = 0;
    size_t used = 0;
    who[0] = '\0';
    for (int i = 0; i < rt->n_services; i++) {
        const struct ives_rt_service *v = &rt->service[i];
        n += v->misses + v->skipped;
        int w = snprintf(who + used, len - used, "%s%s %llu of %llu (%.2f %%)", used ? ", " : "", v->name,
                         (unsigned long long)(v->misses + v->skipped), (unsigned long long)(v->slots + v->skipped),
                         ives_rt_miss_pct(v));
        if (w > 0 && (size_t)w < len - used)
            used += (size_t)w;
    }
    return n;
}

/* A run's stale uses per link (consumer by consumer), and the commands
 * the plant refused, in words. */
static void report_rt_stale(const struct ives_rt_result *rt, char *buf, size_t len)
{
    size_t used = 0;
    buf[0] = '\0';
    for (int i = 0; i < rt->n_uses; i++) {
        const struct ives_rt_use *u = &rt->use[i];
        int w = snprintf(buf + used, len - used, "%s%s -> %s %llu", used ? ", " : "", u->topic, u->consumer,
                         (unsigned long long)u->stale);
        if (w > 0 && (size_t)w < len - used)
            used += (size_t)w;
    }
    if (used < len)
        snprintf(buf + used, len - used, "%scommands refused as stale %llu", used ? "; " : "",
                 (unsigned long long)rt->commands_stale);
}

void ives_report_realtime(FILE *out, const struct ives_run_result *runs, int n_runs)
{
    for (int i = 0; i < n_runs; i++) {
        const struct ives_run_result *r = &runs[i];
        const struct ives_rt_result *rt = r->rt;
        if (!rt)
            continue;
        char who[512], stale[768];
        uint64_t misses = report_rt_misses(rt, who, sizeof who);
        report_rt_stale(rt, stale, sizeof stale);
        fprintf(out, "Real time, run %d: case %d, %s, tau %g ms (%g ms injected on the control link), %.2f s: ",
                i + 1, r->spec.case_no, r->controller, r->spec.tau_ms, rt->injected_control_ms, rt->duration_s);
        if (misses)
            fprintf(out, "%llu PERIODS MISSED (%s)", (unsigned long long)misses, who);
        else
            fprintf(out, "no period missed");
        if (report_passive(r)) {
            char w[512];
            report_outage_windows(rt, w, sizeof w);
            fprintf(out, "; PASSIVE (u = 0) for %.3f s in %u outage%s: %s%s", rt->passive_s, (unsigned)rt->outages,
                    rt->outages == 1 ? "" : "s", w, rt->controller_lost ? " (the controller was lost)" : "");
        } else if (rt->controller_lost) {
            fprintf(out, "; the controller was lost (no statistics from it)");
        }
        fprintf(out, "\nstale uses: %s\n", stale);
        fprintf(out, "%-18s | %8s | %-35s | %7s | %6s | %8s | %6s | %6s\n", "topic", "rate Hz",
                "latency ms:   p50    p90    p99     max", "DDS p50", "lost", "inj lost", "stale", "misses");
        for (int k = 0; k < IVES_NLINKS; k++) {
            const struct ives_rt_link *l = &rt->link[k];
            if (!l->published && !l->consumers)
                continue;
            fprintf(out, "%-18s | %8.1f | %13.3f %6.3f %6.3f %7.3f | %7.3f | %6llu | %8llu | %6llu | %6llu\n",
                    l->name, rt->duration_s > 0 ? l->published / rt->duration_s : 0.0,
                    ives_hist_quantile(&l->release, 0.5) * 1e-6, ives_hist_quantile(&l->release, 0.9) * 1e-6,
                    ives_hist_quantile(&l->release, 0.99) * 1e-6, l->release.max_ns * 1e-6,
                    ives_hist_quantile(&l->arrival, 0.5) * 1e-6, (unsigned long long)l->lost,
                    (unsigned long long)l->injected_lost, (unsigned long long)l->stale,
                    (unsigned long long)l->deadline_misses);
        }
        fprintf(out, "%-18s | %8s | %7s | %-29s | %s\n", "service", "misses", "skipped",
                "wake-up ms:  p50    p99     max", "scheduling");
        for (int k = 0; k < rt->n_services; k++) {
            const struct ives_rt_service *v = &rt->service[k];
            fprintf(out, "%-18s | %8llu | %7llu | %13.3f %6.3f %7.3f | %s\n", v->name,
                    (unsigned long long)v->misses, (unsigned long long)v->skipped,
                    ives_hist_quantile(&v->wake, 0.5) * 1e-6, ives_hist_quantile(&v->wake, 0.99) * 1e-6,
                    v->wake.max_ns * 1e-6, v->sched);
        }
        /* the clocks (docs/deploying.md, "Clocks"): the lab's is the plant's host's */
        fprintf(out, "%-18s | %-38s | %s\n", "clock", "offset from the plant's host, ms", "checks in the run");
        for (int k = 0; k < rt->n_clocks; k++) {
            const struct ives_rt_clock *q = &rt->clock[k];
            if (q->reference)
                fprintf(out, "%-18s | %-38s | -\n", q->name, "the lab's clock");
            else
                fprintf(out, "%-18s | %+14.3f +- %-20.3f | %u, drift %.3f ms at most\n", q->name, q->offset_ms,
                        q->uncertainty_ms, (unsigned)q->probes, q->drift_ms);
        }
        if (rt->clocks_uncertain)
            fprintf(out, "LATENCY UNCORRECTED: a host's clock offset from the plant's is known less well than "
                         "realtime.max_clock_uncertainty_ms (its uncertainty or its drift in the run): the "
                         "latencies above compare stamps of clocks that may differ by more\n");
        if (rt->tau.count)
            fprintf(out, "tau_real, sensing to actuation (%llu steps), ms: min %.3f, p50 %.3f, p99 %.3f, max %.3f\n\n",
                    (unsigned long long)rt->tau.count, rt->tau.min_ns * 1e-6,
                    ives_hist_quantile(&rt->tau, 0.5) * 1e-6, ives_hist_quantile(&rt->tau, 0.99) * 1e-6,
                    rt->tau.max_ns * 1e-6);
        else
            fprintf(out, "tau_real: no command (no active suspension)\n\n");
        if (rt->tau_sched.count)
            fprintf(out, "tau_sched, the extra delay the scheduled gain was set for (%llu periods), ms: "
                    "min %.3f, p50 %.3f, p99 %.3f, max %.3f\n\n", (unsigned long long)rt->tau_sched.count,
                    rt->tau_sched.min_ns * 1e-6, ives_hist_quantile(&rt->tau_sched, 0.5) * 1e-6,
                    ives_hist_quantile(&rt->tau_sched, 0.99) * 1e-6, rt->tau_sched.max_ns * 1e-6);
    }
}

/* The results JSON into path's staged file (ives_file.h), not yet in place. */
static int report_json_stage(struct ives_file_staged *f, const char *path, const struct ives_scenario *s,
                             const struct ives_run_result *runs, int n_runs, struct ives_err *err)
{
    int rc = -1;
    char *text = NULL;
    cJSON *root = cJSON_CreateObject();
    if (!root)
        return ives_err_set(err, "%s: out of memory", path);
    cJSON_AddStringToObject(root, "scenario", s->run.name);
    cJSON *arr = cJSON_AddArrayToObject(root, "runs");
    for (int i = 0; i < n_runs && arr; i++) {
        const struct ives_run_result *r = &runs[i];
        cJSON *o = cJSON_CreateObject();
        if (!o)
            break;
        cJSON_AddItemToArray(arr, o);
        cJSON_AddNumberToObject(o, "case", r->spec.case_no);
        cJSON_AddStringToObject(o, "structure", ives_structure_name(r->spec.structure));
        cJSON_AddStringToObject(o, "controller", r->controller);
        cJSON_AddNumberToObject(o, "tau_ms", r->spec.tau_ms);
        cJSON_AddBoolToObject(o, "uemf", r->spec.uemf);
        cJSON *rms = cJSON_AddObjectToObject(o, "rms");
        if (rms) {
            cJSON_AddNumberToObject(rms, "sma", r->rms.sma);
            cJSON_AddNumberToObject(rms, "sma_wk", r->rms.sma_wk);
            cJSON_AddNumberToObject(rms, "ecc", r->rms.ecc);
            cJSON_AddNumberToObject(rms, "rs", r->rms.rs);
            cJSON_AddNumberToObject(rms, "td", r->rms.td);
        }
        cJSON_AddNumberToObject(o, "u_max_abs", r->u_max_abs);
        cJSON_AddNumberToObject(o, "saturated", r->saturated);
        cJSON *pk = cJSON_AddObjectToObject(o, "peak");
        if (pk) {
            cJSON_AddNumberToObject(pk, "rs", r->peak.rs);
            cJSON_AddNumberToObject(pk, "td", r->peak.td);
            cJSON_AddNumberToObject(pk, "u", r->peak.u);
        }
        cJSON *cmd = cJSON_AddObjectToObject(o, "commands");
        if (cmd) {
            cJSON_AddNumberToObject(cmd, "applied", (double)r->commands_applied);
            cJSON_AddNumberToObject(cmd, "clamped", (double)r->commands_clamped);
        }
        if (r->rt)
            report_json_realtime(o, r->rt);
    }
    text = cJSON_Print(root);
    if (!text) {
        ives_err_set(err, "%s: out of memory", path);
        goto out_free_json;
    }
    if (ives_file_stage(f, path, "--json", text, err) < 0)
        goto out_free_text;
    rc = 0;

out_free_text:
    cJSON_free(text);
out_free_json:
    cJSON_Delete(root);
    return rc;
}

/* A 2x2 figure of SMA and ECC in time and frequency for the listed runs. */
static void gnuplot_figure(FILE *gp, const char *png, const char *title,
                           const struct ives_run_result *const *list, const char *const *labels, int n,
                           const struct ives_scenario *s)
{
    fprintf(gp, "set terminal pngcairo size 1400,900 font 'Sans,10'\nset output '%s'\n", png);
    fprintf(gp, "set datafile separator ','\nset key top right\nset grid\n");
    fprintf(gp, "set multiplot layout 2,2 title '%s'\n", title);
    const char *panels[4][4] = {
        {"(a) SMA time response", "t (s)", "SMA (m/s^2)", "2"},
        {"(b) SMA frequency response", "f (Hz)", "SMA amplitude (m/s^2)", "2"},
        {"(c) ECC time response", "t (s)", "ECC (m)", "5"},
        {"(d) ECC frequency response", "f (Hz)", "ECC amplitude (m)", "3"},
    };
    for (int p = 0; p < 4; p++) {
        bool spec = p == 1 || p == 3;
        fprintf(gp, "set title '%s'\nset xlabel '%s'\nset ylabel '%s'\n", panels[p][0], panels[p][1], panels[p][2]);
        /* SMA lives below the wheel-hop modes; the ECC spectrum reaches the
         * SRM stroke frequency (N_r q omega / 2 pi, 484 Hz at 40 m/s). */
        if (spec)
            fprintf(gp, "set xrange [0:%d]\n", p == 1 ? 100 : 600);
        else
            fprintf(gp, "set xrange [%g:%g]\n", s->run.rms_start_s, s->run.rms_end_s);
        fprintf(gp, "plot ");
        for (int i = 0; i < n; i++) {
            char stem[128];
            ives_run_result_stem(list[i], stem, sizeof stem);
            fprintf(gp, "%s'%s%s.csv' every ::1 using 1:%s with lines title '%s'", i ? ", " : "",
                    stem, spec ? "_spectrum" : "", panels[p][3], labels[i]);
        }
        fprintf(gp, "\n");
    }
    fprintf(gp, "unset multiplot\nunset output\n");
}

int ives_report_gnuplot(const char *dir, const char *script, struct ives_err *err)
{
    pid_t pid = fork();
    if (pid < 0)
        return ives_err_set(err, "gnuplot: fork failed: %s", strerror(errno));
    if (pid == 0) {
        if (chdir(dir) != 0)
            _exit(126);
        execlp("gnuplot", "gnuplot", script, (char *)NULL);
        _exit(127);
    }
    int status = 0;
    if (waitpid(pid, &status, 0) < 0)
        return ives_err_set(err, "gnuplot: wait failed: %s", strerror(errno));
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return ives_err_set(err, "gnuplot %s/%s failed (exit %d%s)", dir, script,
                            WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                            WIFEXITED(status) && WEXITSTATUS(status) == 127 ? ": gnuplot not found" : "");
    return 0;
}

/* A run's tau_real histogram as CSV (ms, count), for its figure. */
static int write_tau_csv(const char *dir, const struct ives_run_result *r, struct ives_err *err)
{
    char stem[128], path[CFG_PATH_MAX + 160];
    ives_run_result_stem(r, stem, sizeof stem);
    if (join_path(path, sizeof path, dir, stem, "_tau.csv", err) < 0)
        return -1;
    FILE *fp = fopen(path, "w");
    if (!fp)
        return ives_err_set(err, "%s: cannot write: %s", path, strerror(errno));
    fprintf(fp, "tau_lo_ms,tau_hi_ms,count\n");
    for (int b = 0; b < IVES_HIST_BINS; b++) {
        if (!r->rt->tau.bin[b])
            continue;
        int64_t lo, hi;
        ives_hist_bin_bounds(b, &lo, &hi);
        if (b == IVES_HIST_BINS - 1)
            hi = lo;
        fprintf(fp, "%.6f,%.6f,%u\n", lo * 1e-6, hi * 1e-6, r->rt->tau.bin[b]);
    }
    return ives_file_close_stream(fp, path, err);
}

static int write_plots(const char *dir, const struct ives_scenario *s,
                       const struct ives_run_result *runs, int n_runs, struct ives_err *err)
{
    char path[CFG_PATH_MAX + 64];
    if (join_path(path, sizeof path, dir, "figures.gp", "", err) < 0)
        return -1;
    FILE *gp = fopen(path, "w");
    if (!gp)
        return ives_err_set(err, "%s: cannot write: %s", path, strerror(errno));
    int figures = 0;
    if (s->tables.fig9_case > 0) {
        int c = s->tables.fig9_case;
        double tau = s->cases[c - 1].structure == PLANT_ASS_DVAS ? s->controller.tau_ms : 0.0;
        const struct ives_run_result *list[2] = {find_run(runs, n_runs, c, tau, 0),
                                                find_run(runs, n_runs, c, tau, 1)};
        const char *labels[2] = {"without UEMF", "with UEMF"};
        if (list[0] && list[1]) {
            gnuplot_figure(gp, "fig9.png", "Fig. 9: coupling of SMA, ECC and the UEMF", list, labels, 2, s);
            figures++;
        }
    }
    {
        const struct ives_run_result *list[IVES_NCASES];
        char labels_buf[IVES_NCASES][32];
        const char *labels[IVES_NCASES];
        int n = 0;
        for (int i = 0; i < s->tables.table2_cases.count; i++) {
            int c = s->tables.table2_cases.v[i];
            double tau = s->cases[c - 1].structure == PLANT_ASS_DVAS ? s->controller.tau_ms : 0.0;
            const struct ives_run_result *x = find_run(runs, n_runs, c, tau, s->run.uemf);
            if (!x)
                continue;
            snprintf(labels_buf[n], sizeof labels_buf[n], "Case %d", c);
            labels[n] = labels_buf[n];
            list[n++] = x;
        }
        if (n > 0) {
            gnuplot_figure(gp, "fig11.png", "Fig. 11: responses of the four cases", list, labels, n, s);
            figures++;
        }
    }
    /* the tau_real histogram of every real-time run */
    for (int i = 0; i < n_runs; i++) {
        const struct ives_run_result *r = &runs[i];
        if (!r->rt || !r->rt->tau.count)
            continue;
        char stem[128];
        ives_run_result_stem(r, stem, sizeof stem);
        if (write_tau_csv(dir, r, err) < 0) {
            fclose(gp);
            return -1;
        }
        fprintf(gp, "reset\nset terminal pngcairo size 900,500 font 'Sans,10'\nset output '%s_tau.png'\n", stem);
        fprintf(gp, "set termoption noenhanced\nset datafile separator ','\nset grid\nset style fill solid 0.6\n");
        fprintf(gp, "set title 'tau_real, sensing to actuation: case %d, %s, tau %g ms, %llu steps'\n",
                r->spec.case_no, r->controller, r->spec.tau_ms, (unsigned long long)r->rt->tau.count);
        fprintf(gp, "set xlabel 'tau_real (ms)'\nset ylabel 'steps'\nset logscale y\nset yrange [0.8:*]\n");
        fprintf(gp, "plot '%s_tau.csv' every ::1 using (($1+$2)/2):3:($2-$1) with boxes notitle\n"
                    "unset output\n", stem);
        figures++;
    }
    if (ives_file_close_stream(gp, path, err) < 0)
        return -1;
    if (figures == 0)
        return 0;
    return ives_report_gnuplot(dir, "figures.gp", err);

}

/* mkdir of one folder of a path that may exist; the first one made goes
 * into created (when not NULL and still ""). */
static int report_mkdir(const char *buf, char *created, struct ives_err *err)
{
    if (mkdir(buf, 0777) == 0) {
        if (created && !created[0])
            memcpy(created, buf, strlen(buf) + 1);
        return 0;
    }
    if (errno != EEXIST)
        return ives_err_set(err, "%s: cannot create: %s", buf, strerror(errno));
    return 0;
}

/* ives_report_make_dir, naming in created (CFG_PATH_MAX bytes, NULL: not
 * asked) the outermost folder it made, "" when dir existed. */
static int report_make_dir(const char *dir, char *created, struct ives_err *err)
{
    char buf[CFG_PATH_MAX];
    if (created)
        created[0] = '\0';
    if (strlen(dir) >= sizeof buf)
        return ives_err_set(err, "%s: path is too long", dir);
    memcpy(buf, dir, strlen(dir) + 1);
    for (char *p = buf + 1; *p; p++) {
        if (*p == '/') {
            *p = '\0';
            if (report_mkdir(buf, created, err) < 0)
                return -1;
            *p = '/';
        }
    }
    return report_mkdir(buf, created, err);
}

int ives_report_make_dir(const char *dir, struct ives_err *err)
{
    return report_make_dir(dir, NULL, err);
}

/* Removes the --out folder and the parents that begin created for it, from
 * the innermost out, each only if empty: a folder that existed before, or
 * that holds what others put there (a recorder's topics.incomplete/), stays. */
static void report_remove_created(struct ives_report_out *o)
{
    size_t top = strlen(o->created);
    char d[CFG_PATH_MAX];
    memcpy(d, o->dir, sizeof d);
    o->created[0] = '\0';
    size_t n = strlen(d);
    while (top > 0 && n >= top) {
        if (rmdir(d) != 0 && errno != ENOENT)
            return;
        /* up one folder: past the trailing slashes, then the last name */
        while (n > 1 && d[n - 1] == '/')
            d[--n] = '\0';
        while (n > 0 && d[n - 1] != '/')
            d[--n] = '\0';
        while (n > 1 && d[n - 1] == '/')
            d[--n] = '\0';
    }
}

/* Moves every file of src into dst, then removes src; with move false,
 * only checks that each one's target in dst is absent or a regular file
 * (not a symlink, a device, a FIFO or a folder), so that nothing is moved
 * unless everything can be. */
static int move_files(const char *src, const char *dst, bool move, struct ives_err *err)
{
    DIR *d = opendir(src);
    if (!d)
        return ives_err_set(err, "%s: cannot open: %s", src, strerror(errno));
    int rc = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        char a[CFG_PATH_MAX + 300], b[CFG_PATH_MAX + 300];
        if (join_path(a, sizeof a, src, e->d_name, "", err) < 0 ||
            join_path(b, sizeof b, dst, e->d_name, "", err) < 0) {
            rc = -1;
            break;
        }
        if (!move && ives_file_check_target(b, "--out", err) < 0) {
            rc = -1;
            break;
        }
        if (move && rename(a, b) != 0) {
            rc = ives_err_set(err, "%s: cannot move into %s: %s", a, dst, strerror(errno));
            break;
        }
    }
    closedir(d);
    if (rc == 0 && move)
        rmdir(src);
    return rc;
}

static void remove_tree_files(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        char a[CFG_PATH_MAX + 300];
        if (join_path(a, sizeof a, dir, e->d_name, "", NULL) == 0)
            remove(a);
    }
    closedir(d);
    rmdir(dir);
}

int ives_report_out_begin(struct ives_report_out *o, const char *dir, struct ives_err *err)
{
    memset(o, 0, sizeof *o);
    if (!dir)
        return 0;
    if (strlen(dir) >= sizeof o->dir)
        return ives_err_set(err, "%s: path is too long", dir);
    memcpy(o->dir, dir, strlen(dir) + 1);
    char stem[32];
    snprintf(stem, sizeof stem, ".partial%ld", (long)getpid());
    if (report_make_dir(dir, o->created, err) < 0 ||
        join_path(o->staging, sizeof o->staging, dir, stem, "", err) < 0)
        goto out_remove;
    if (mkdir(o->staging, 0777) != 0) {
        ives_err_set(err, "%s: cannot create: %s", o->staging, strerror(errno));
        goto out_remove;
    }
    return 0;
out_remove:
    o->staging[0] = '\0';
    report_remove_created(o);
    return -1;
}

const char *ives_report_out_staging(const struct ives_report_out *o)
{
    return o->staging[0] ? o->staging : NULL;
}

int ives_report_save(struct ives_report_out *o, const char *json, const struct ives_scenario *s,
                     const struct ives_run_result *runs, int n_runs, struct ives_err *err)
{
    struct ives_file_staged jf = {.tmp = ""};
    if ((o->staging[0] && write_plots(o->staging, s, runs, n_runs, err) < 0) ||
        (json && report_json_stage(&jf, json, s, runs, n_runs, err) < 0)) {
        ives_file_discard(&jf);
        ives_report_out_abort(o);
        return -1;
    }
    return ives_report_commit(o, &jf, err);
}

int ives_report_commit(struct ives_report_out *o, struct ives_file_staged *json, struct ives_err *err)
{
    bool out = o->staging[0] != '\0', has_json = json->tmp[0] != '\0';
    /* every part is written: check every target, then rename them all */
    if (out && move_files(o->staging, o->dir, false, err) < 0)
        goto out_abort;
    if (ives_file_commit(json, "--json", err) < 0)
        goto out_abort;
    if (out && move_files(o->staging, o->dir, true, err) < 0) {
        if (has_json)
            unlink(json->path); /* the JSON of a run whose --out failed is not left as if all went well */
        goto out_abort;
    }
    o->staging[0] = '\0';
    o->created[0] = '\0'; /* it holds the results now */
    return 0;
out_abort:
    ives_file_discard(json);
    ives_report_out_abort(o);
    return -1;
}

void ives_report_out_abort(struct ives_report_out *o)
{
    if (o->staging[0])
        remove_tree_files(o->staging);
    o->staging[0] = '\0';
    /* a failed run leaves no --out folder of its own making */
    report_remove_created(o);
}

/* The fixed names of the figures write_plots draws into --out, and the
 * suffixes of each run's own files there (ives_run_result and write_plots). */
static const char *const report_figures[] = {"figures.gp", "fig9.png", "fig11.png"};
static const char *const report_run_files[] = {".csv", "_spectrum.csv", "_tau.csv", "_tau.png"};

/* outdir/stem suffix against the inputs: a file --out would replace. */
static int report_check_out_file(const char *outdir, const char *stem, const char *suffix,
                                 const struct ives_file_input *in, int n, struct ives_err *err)
{
    char path[CFG_PATH_MAX + 300];
    if (join_path(path, sizeof path, outdir, stem, suffix, err) < 0)
        return -1;
    return ives_file_check_not_input(path, "--out", in, n, err);
}

/* Every file that would be written into outdir for the runs of s (none
 * when s is NULL) and the caller's names, against the inputs. */
static int report_check_out_files(const char *outdir, const struct ives_report_inputs *ri,
                                  const struct ives_file_input *in, int n, struct ives_err *err)
{
    for (int i = 0; i < ri->n_names; i++)
        if (report_check_out_file(outdir, ri->names[i], "", in, n, err) < 0)
            return -1;
    if (!ri->s)
        return 0;
    for (size_t i = 0; i < sizeof report_figures / sizeof report_figures[0]; i++)
        if (report_check_out_file(outdir, report_figures[i], "", in, n, err) < 0)
            return -1;
    struct ives_run_spec *specs = malloc(sizeof *specs * IVES_MAX_RUNS);
    if (!specs)
        return ives_err_set(err, "--out %s: out of memory", outdir);
    /* runs the scenario cannot make are refused here as the run would refuse them */
    int rc = 0, n_runs = ives_scenario_runs(ri->s, specs, IVES_MAX_RUNS, err);
    for (int r = 0; r < n_runs && rc == 0; r++) {
        struct ives_run_result res = {.spec = specs[r]};
        char stem[128];
        ives_run_result_stem(&res, stem, sizeof stem);
        for (size_t k = 0; k < sizeof report_run_files / sizeof report_run_files[0] && rc == 0; k++)
            rc = report_check_out_file(outdir, stem, report_run_files[k], in, n, err);
    }
    free(specs);
    return n_runs < 0 ? -1 : rc;
}

/* ives_report_check_paths against the inputs in[0..n). */
static int report_check_outputs(const char *json, const char *outdir, const struct ives_report_inputs *ri,
                                const struct ives_file_input *in, int n, struct ives_err *err)
{
    if (json && (ives_file_check_not_input(json, "--json", in, n, err) < 0 ||
                 ives_file_check_output(json, "--json", err) < 0))
        return -1;
    if (outdir) {
        struct stat st;
        if (ives_file_check_not_input(outdir, "--out", in, n, err) < 0 ||
            ives_file_check_out_dir(outdir, "--out", err) < 0 || report_check_out_files(outdir, ri, in, n, err) < 0)
            return -1;
        /* ives_file_check_out_dir refused anything but a folder */
        if (stat(outdir, &st) == 0) {
            if (access(outdir, W_OK) != 0)
                return ives_err_set(err, "--out %s: not a writable folder", outdir);
        } else {
            /* created at the end, with its missing parents: the nearest
             * existing ancestor must be writable */
            char up[CFG_PATH_MAX];
            snprintf(up, sizeof up, "%s", outdir);
            for (;;) {
                char parent[CFG_PATH_MAX];
                ives_file_parent(up, parent, sizeof parent);
                if (stat(parent, &st) == 0) {
                    if (!S_ISDIR(st.st_mode) || access(parent, W_OK) != 0)
                        return ives_err_set(err, "--out %s: cannot create it in %s", outdir, parent);
                    break;
                }
                if (strcmp(parent, up) == 0 || strcmp(parent, ".") == 0 || strcmp(parent, "/") == 0)
                    break;
                snprintf(up, sizeof up, "%s", parent);
            }
        }
    }
    return 0;
}

int ives_report_check_paths(const char *json, const char *outdir, const struct ives_report_inputs *ri,
                            struct ives_err *err)
{
    static const struct ives_report_inputs none = {0};
    if (!ri)
        ri = &none;
    int max = (ri->s ? IVES_SCENARIO_INPUTS_MAX : 0) + ri->n_more, n = 0;
    struct ives_file_input *in = malloc(sizeof *in * (size_t)(max > 0 ? max : 1));
    if (!in)
        return ives_err_set(err, "out of memory");
    if (ri->s)
        n = ives_scenario_inputs(ri->s, in, IVES_SCENARIO_INPUTS_MAX);
    for (int i = 0; i < ri->n_more; i++)
        in[n++] = ri->more[i];
    int rc = report_check_outputs(json, outdir, ri, in, n, err);
    free(in);
    return rc;
}
