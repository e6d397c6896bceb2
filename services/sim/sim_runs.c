/*
 * sim_runs: the run list of a scenario, as a table or as JSON (sim_runs.h);
 * in JSON, an ass_dvas run also gives its controller's K (N/m, N/(m/s), in
 * the order of the plant state's x22), u_max (N) and delay in controller
 * periods.
 * Periods in ms, durations in s, stamps in ns.
 */
#include "sim_runs.h"

#include <cjson/cJSON.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>

#include "ives_exchange.h"
#include "ives_exchange_rule.h"
#include "ives_lab.h"

/* Topic t in a run: its period (ns), last stamp (ns) and samples; 0 samples
 * when it is not published in the run. */
struct sim_topic_run {
    int64_t period_ns, last_ns;
    int64_t samples;
};

static struct sim_topic_run sim_topic_run(const struct ives_scenario *s, const struct ives_exchange *x,
                                          const struct ives_run_spec *spec, enum ives_topic t)
{
    struct sim_topic_run r = {.period_ns = ives_topic_period_ns(s, t), .last_ns = -1, .samples = 0};
    if (ives_topic_in_spec(spec, t)) {
        r.last_ns = ives_topic_run_last_stamp(s, x, t);
        r.samples = r.last_ns / r.period_ns + 1;
    }
    return r;
}

static const char *sim_gains_name(const struct ives_run_spec *spec, const struct controller_gains *gains)
{
    return spec->structure == PLANT_ASS_DVAS ? gains[spec->case_no - 1].name : NULL;
}

static void sim_print_table(FILE *out, const struct ives_scenario *s, const struct ives_exchange *x,
                            const struct ives_run_spec *specs, int n, const struct controller_gains *gains,
                            uint64_t hash)
{
    fprintf(out, "scenario_hash %016" PRIx64 "\n", hash);
    fprintf(out, "every run lasts %g s: %lld base steps of %lld ns; a topic of period P has the samples "
            "stamped 0, P, ..., its last stamp (T/P + 1)\n", s->run.duration_s, (long long)x->n_steps,
            (long long)x->h_ns);
    fprintf(out, "%-9s | %-4s | %-14s | %-18s | %6s | %-4s", "run_index", "case", "structure", "gains", "tau_ms",
            "uemf");
    for (int t = 0; t < IVES_NTOPICS; t++)
        fprintf(out, " | %-24s", ives_topic_name((enum ives_topic)t));
    fprintf(out, "\n");
    for (int i = 0; i < n; i++) {
        const struct ives_run_spec *spec = &specs[i];
        const char *g = sim_gains_name(spec, gains);
        fprintf(out, "%-9d | %-4d | %-14s | %-18s | %6g | %-4s", i, spec->case_no, ives_structure_name(spec->structure),
                g ? g : "-", spec->tau_ms, spec->uemf ? "yes" : "no");
        for (int t = 0; t < IVES_NTOPICS; t++) {
            struct sim_topic_run r = sim_topic_run(s, x, spec, (enum ives_topic)t);
            char cell[64];
            if (r.samples)
                snprintf(cell, sizeof cell, "%g ms, %lld to %g s", r.period_ns * 1e-6, (long long)r.samples,
                         r.last_ns * 1e-9);
            else
                snprintf(cell, sizeof cell, "none");
            fprintf(out, " | %-24s", cell);
        }
        fprintf(out, "\n");
    }
}

static int sim_print_json(FILE *out, const struct ives_scenario *s, const struct ives_exchange *x,
                          const struct ives_run_spec *specs, int n, const struct controller_gains *gains,
                          uint64_t hash, struct ives_err *err)
{
    cJSON *root = cJSON_CreateObject();
    char hex[20];
    snprintf(hex, sizeof hex, "%016" PRIx64, hash);
    bool ok = root && cJSON_AddStringToObject(root, "scenario_hash", hex) &&
              cJSON_AddNumberToObject(root, "duration_s", s->run.duration_s) &&
              cJSON_AddNumberToObject(root, "exchange_ns", (double)x->h_ns) &&
              cJSON_AddNumberToObject(root, "base_steps", (double)x->n_steps);
    cJSON *runs = ok ? cJSON_AddArrayToObject(root, "runs") : NULL;
    ok = ok && runs;
    for (int i = 0; ok && i < n; i++) {
        const struct ives_run_spec *spec = &specs[i];
        const char *g = sim_gains_name(spec, gains);
        cJSON *r = cJSON_CreateObject();
        ok = r && cJSON_AddItemToArray(runs, r) && cJSON_AddNumberToObject(r, "run_index", i) &&
             cJSON_AddNumberToObject(r, "case", spec->case_no) &&
             cJSON_AddStringToObject(r, "structure", ives_structure_name(spec->structure)) &&
             (g ? cJSON_AddStringToObject(r, "gains", g) != NULL : cJSON_AddNullToObject(r, "gains") != NULL) &&
             cJSON_AddNumberToObject(r, "tau_ms", spec->tau_ms) && cJSON_AddBoolToObject(r, "uemf", spec->uemf) &&
             cJSON_AddNumberToObject(r, "duration_s", s->run.duration_s);
        /* what a controller of its own needs (docs/protocol.md): u = sat(K x) */
        if (ok && g) {
            const struct controller_gains *cg = &gains[spec->case_no - 1];
            const double period_ns = (double)ives_topic_period_ns(s, IVES_T_CONTROL);
            cJSON *k = cJSON_CreateDoubleArray(cg->k, IVES_NSTATE22);
            ok = k && cJSON_AddItemToObject(r, "k", k) && cJSON_AddNumberToObject(r, "u_max_n", s->controller.u_max_n) &&
                 cJSON_AddNumberToObject(r, "delay_periods", round(spec->tau_ms * 1e6 / period_ns)) &&
                 cJSON_AddBoolToObject(r, "gain_schedule", cg->n_schedule > 0);
        }
        cJSON *topics = ok ? cJSON_AddObjectToObject(r, "topics") : NULL;
        ok = ok && topics;
        for (int t = 0; ok && t < IVES_NTOPICS; t++) {
            struct sim_topic_run tr = sim_topic_run(s, x, spec, (enum ives_topic)t);
            cJSON *o = cJSON_AddObjectToObject(topics, ives_topic_name((enum ives_topic)t));
            ok = o && cJSON_AddNumberToObject(o, "period_ns", (double)tr.period_ns) &&
                 cJSON_AddNumberToObject(o, "samples", (double)tr.samples) &&
                 cJSON_AddNumberToObject(o, "last_stamp_ns", (double)tr.last_ns);
        }
    }
    char *text = ok ? cJSON_Print(root) : NULL;
    cJSON_Delete(root);
    if (!text)
        return ives_err_set(err, "--print-runs json: out of memory");
    fprintf(out, "%s\n", text);
    free(text);
    return 0;
}

int sim_print_runs(FILE *out, const struct ives_scenario *s, const struct ives_run_spec *specs, int n,
                   const struct controller_gains *gains, uint64_t hash, enum sim_runs_format format,
                   struct ives_err *err)
{
    struct ives_exchange x;
    ives_exchange_init(&x, s);
    if (format == SIM_RUNS_JSON)
        return sim_print_json(out, s, &x, specs, n, gains, hash, err);
    sim_print_table(out, s, &x, specs, n, gains, hash);
    return 0;
}
