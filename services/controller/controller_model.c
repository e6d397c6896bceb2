/*
 * controller_model: the ASS delayed state feedback of paper eq. 29,
 *   u(t_n + P) = sat(K x(t_n - tau), u_max),
 * with x the eq. 22 state (5 velocities in m/s, 4 deflections in m), K in
 * N/(m/s) and N/m, u in N, tau and the controller period P in s. The gains
 * come from a JSON file (the paper's K_t and K_c of Section 4.1 are presets in
 * deploy/gains/). Sign convention and delays: docs/model.md.
 */
#include "controller_model.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const controller_state_names[IVES_NSTATE22] = {
    "zdot_s", "zdot_mr", "zdot_ms", "zdot_ax", "zdot_t",
    "z_ax - z_s", "z_ms - z_mr", "z_ax - z_ms", "z_ax - z_t",
};

const char *controller_state_name(int i)
{
    if (i < 0 || i >= IVES_NSTATE22)
        return "?";
    return controller_state_names[i];
}

/* ------------------------------------------------------------------ gains */

static const char *controller_json_type(const cJSON *item)
{
    if (cJSON_IsNumber(item)) return "number";
    if (cJSON_IsString(item)) return "string";
    if (cJSON_IsArray(item)) return "array";
    if (cJSON_IsObject(item)) return "object";
    if (cJSON_IsBool(item)) return "boolean";
    if (cJSON_IsNull(item)) return "null";
    return "unknown value";
}

/* Reads at most CONTROLLER_GAINS_FILE_MAX bytes; one byte more means "too big",
 * which also works for pipes and files whose size changes while read. */
static int controller_read_file(const char *path, char **out_buf, size_t *out_len,
                                struct ives_err *err)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return ives_err_set(err, "%s: cannot open gains file: %s", path, strerror(errno));

    int rc = -1;
    size_t cap = (size_t)CONTROLLER_GAINS_FILE_MAX + 1;
    char *buf = malloc(cap + 1);
    if (!buf) {
        ives_err_set(err, "%s: out of memory reading gains file", path);
        goto out_close_file;
    }
    size_t len = 0;
    while (len < cap) {
        size_t got = fread(buf + len, 1, cap - len, f);
        if (got == 0)
            break;
        len += got;
    }
    if (ferror(f)) {
        ives_err_set(err, "%s: cannot read gains file: %s", path, strerror(errno));
        goto out_free_buf;
    }
    if (len > (size_t)CONTROLLER_GAINS_FILE_MAX) {
        ives_err_set(err, "%s: gains file is larger than %d bytes (1 MiB); refused",
                     path, CONTROLLER_GAINS_FILE_MAX);
        goto out_free_buf;
    }
    buf[len] = '\0';
    *out_buf = buf;
    *out_len = len;
    buf = NULL;
    rc = 0;
out_free_buf:
    free(buf);
out_close_file:
    fclose(f);
    return rc;
}

/* Line and column (both from 1) of byte `offset` in buf. */
static void controller_text_position(const char *buf, size_t offset, int *line, int *column)
{
    int l = 1;
    size_t line_start = 0;
    for (size_t i = 0; i < offset; i++) {
        if (buf[i] == '\n') {
            l++;
            line_start = i + 1;
        }
    }
    *line = l;
    *column = (int)(offset - line_start) + 1;
}

static int controller_is_json_space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

static int controller_parse_optional_number(const char *path, const cJSON *item,
                                            const char *key, double *value,
                                            struct ives_err *err)
{
    if (!cJSON_IsNumber(item))
        return ives_err_set(err, "%s: key '%s': is a %s, expected a number",
                            path, key, controller_json_type(item));
    if (!ives_finite(item->valuedouble))
        return ives_err_set(err, "%s: key '%s': is not finite (%g); a literal beyond "
                            "+-1.8e308 overflows a double", path, key, item->valuedouble);
    *value = item->valuedouble;
    return 0;
}

static int controller_parse_k(const char *path, const cJSON *item, double k[IVES_NSTATE22],
                              struct ives_err *err)
{
    if (!cJSON_IsArray(item))
        return ives_err_set(err, "%s: key 'K': is a %s, expected an array of %d numbers "
                            "(eq. 22 state order)", path, controller_json_type(item),
                            IVES_NSTATE22);
    int n = cJSON_GetArraySize(item);
    if (n != IVES_NSTATE22)
        return ives_err_set(err, "%s: key 'K': has %d elements, expected exactly %d "
                            "(eq. 22 state: zdot_s, zdot_mr, zdot_ms, zdot_ax, zdot_t, "
                            "z_ax - z_s, z_ms - z_mr, z_ax - z_ms, z_ax - z_t)",
                            path, n, IVES_NSTATE22);
    int i = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, item) {
        if (!cJSON_IsNumber(e))
            return ives_err_set(err, "%s: key 'K'[%d] (gain on %s): is a %s, expected a number",
                                path, i, controller_state_names[i], controller_json_type(e));
        if (!ives_finite(e->valuedouble))
            return ives_err_set(err, "%s: key 'K'[%d] (gain on %s): is not finite (%g); a "
                                "literal beyond +-1.8e308 overflows a double",
                                path, i, controller_state_names[i], e->valuedouble);
        k[i] = e->valuedouble;
        i++;
    }
    return 0;
}

/* The solver record ives-synth writes: {"name", "status", "status_text",
 * "rel_gap", "primal_obj", "dual_obj"}; only status and rel_gap are kept. */
static int controller_parse_solver(const char *path, const cJSON *obj, struct controller_gains *g,
                                   struct ives_err *err)
{
    if (!cJSON_IsObject(obj))
        return ives_err_set(err, "%s: key 'solver': is a %s, expected an object", path,
                            controller_json_type(obj));
    const cJSON *item;
    cJSON_ArrayForEach(item, obj) {
        const char *key = item->string ? item->string : "";
        if (strcmp(key, "name") == 0 || strcmp(key, "status_text") == 0) {
            if (!cJSON_IsString(item))
                return ives_err_set(err, "%s: key 'solver.%s': expected a string", path, key);
        } else if (strcmp(key, "status") == 0) {
            if (!cJSON_IsNumber(item) || item->valuedouble != (double)(int)item->valuedouble)
                return ives_err_set(err, "%s: key 'solver.status': expected an integer", path);
            g->solver_status = (int)item->valuedouble;
        } else if (strcmp(key, "rel_gap") == 0 || strcmp(key, "primal_obj") == 0 ||
                   strcmp(key, "dual_obj") == 0) {
            double v = NAN;
            if (controller_parse_optional_number(path, item, key, &v, err) != 0)
                return -1;
            if (strcmp(key, "rel_gap") == 0)
                g->solver_rel_gap = v;
        } else {
            return ives_err_set(err, "%s: unknown key 'solver.%.64s' (allowed: name, status, "
                                "status_text, rel_gap, primal_obj, dual_obj)", path, key);
        }
    }
    return 0;
}

static int controller_parse_gains(const char *path, const cJSON *root,
                                  struct controller_gains *g, struct ives_err *err)
{
    if (!cJSON_IsObject(root))
        return ives_err_set(err, "%s: top level is a %s, expected a JSON object with keys "
                            "'name' and 'K'", path, controller_json_type(root));

    int seen_name = 0, seen_k = 0, seen_gamma = 0, seen_tau = 0, seen_source = 0;
    int seen_hash = 0, seen_eta = 0, seen_rho = 0, seen_solver = 0;
    const cJSON *item;
    cJSON_ArrayForEach(item, root) {
        const char *key = item->string ? item->string : "";
        int *seen;
        if (strcmp(key, "name") == 0) seen = &seen_name;
        else if (strcmp(key, "K") == 0) seen = &seen_k;
        else if (strcmp(key, "gamma") == 0) seen = &seen_gamma;
        else if (strcmp(key, "tau_max_ms") == 0) seen = &seen_tau;
        else if (strcmp(key, "source") == 0) seen = &seen_source;
        else if (strcmp(key, "plant_hash") == 0) seen = &seen_hash;
        else if (strcmp(key, "eta") == 0) seen = &seen_eta;
        else if (strcmp(key, "rho") == 0) seen = &seen_rho;
        else if (strcmp(key, "solver") == 0) seen = &seen_solver;
        else
            return ives_err_set(err, "%s: unknown key '%.64s' (allowed: name, K, gamma, "
                                "tau_max_ms, source, plant_hash, eta, rho, solver)", path, key);
        /* cJSON keeps duplicates; the second would silently win or lose. */
        if (*seen)
            return ives_err_set(err, "%s: key '%s' appears more than once", path, key);
        *seen = 1;

        if (seen == &seen_name) {
            if (!cJSON_IsString(item))
                return ives_err_set(err, "%s: key 'name': is a %s, expected a string",
                                    path, controller_json_type(item));
            size_t len = strlen(item->valuestring);
            if (len == 0)
                return ives_err_set(err, "%s: key 'name': is empty", path);
            if (len >= CONTROLLER_NAME_MAX)
                return ives_err_set(err, "%s: key 'name': is %zu characters long, at most "
                                    "%d allowed", path, len, CONTROLLER_NAME_MAX - 1);
            memcpy(g->name, item->valuestring, len + 1);
        } else if (seen == &seen_k) {
            if (controller_parse_k(path, item, g->k, err) != 0)
                return -1;
        } else if (seen == &seen_gamma) {
            if (controller_parse_optional_number(path, item, "gamma", &g->gamma, err) != 0)
                return -1;
            if (!(g->gamma > 0.0))
                return ives_err_set(err, "%s: key 'gamma': is %g, must be > 0 (an H-infinity "
                                    "bound)", path, g->gamma);
        } else if (seen == &seen_tau) {
            if (controller_parse_optional_number(path, item, "tau_max_ms", &g->tau_max_ms,
                                                 err) != 0)
                return -1;
            if (!(g->tau_max_ms >= 0.0))
                return ives_err_set(err, "%s: key 'tau_max_ms': is %g, must be >= 0",
                                    path, g->tau_max_ms);
        } else if (seen == &seen_hash) {
            if (!cJSON_IsString(item) || strlen(item->valuestring) >= CONTROLLER_HASH_MAX ||
                item->valuestring[0] == '\0')
                return ives_err_set(err, "%s: key 'plant_hash': expected a non-empty string of at "
                                    "most %d characters", path, CONTROLLER_HASH_MAX - 1);
            memcpy(g->plant_hash, item->valuestring, strlen(item->valuestring) + 1);
        } else if (seen == &seen_eta || seen == &seen_rho) {
            double *dst = seen == &seen_eta ? &g->eta : &g->rho;
            if (controller_parse_optional_number(path, item, key, dst, err) != 0)
                return -1;
            if (!(*dst > 0.0))
                return ives_err_set(err, "%s: key '%s': is %g, must be > 0", path, key, *dst);
        } else if (seen == &seen_solver) {
            if (controller_parse_solver(path, item, g, err) != 0)
                return -1;
        } else {
            if (!cJSON_IsString(item))
                return ives_err_set(err, "%s: key 'source': is a %s, expected a string",
                                    path, controller_json_type(item));
        }
    }
    if (!seen_name)
        return ives_err_set(err, "%s: missing required key 'name'", path);
    if (!seen_k)
        return ives_err_set(err, "%s: missing required key 'K' (%d gains, eq. 22 state order)",
                            path, IVES_NSTATE22);
    return 0;
}

int controller_gains_load(const char *path, struct controller_gains *g, struct ives_err *err)
{
    if (!path || !g)
        return ives_err_set(err, "controller_gains_load: NULL path or gains");

    char *buf = NULL;
    size_t len = 0;
    if (controller_read_file(path, &buf, &len, err) != 0)
        return -1;

    int rc = -1;
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(buf, len, &end, 0);
    if (!root) {
        size_t off = (end && end >= buf && (size_t)(end - buf) <= len) ? (size_t)(end - buf) : len;
        size_t first = 0;
        while (first < len && controller_is_json_space(buf[first]))
            first++;
        if (first == len) {
            ives_err_set(err, "%s: not JSON: the file is empty", path);
        } else {
            int line, column;
            controller_text_position(buf, off, &line, &column);
            ives_err_set(err, "%s: not JSON: parse error at line %d, column %d (byte offset %zu)",
                         path, line, column, off);
        }
        goto out_free_buf;
    }
    /* Parsing stops after the first value; anything but space after it is an error. */
    size_t off = (size_t)(end - buf);
    while (off < len && controller_is_json_space(buf[off]))
        off++;
    if (off < len) {
        int line, column;
        controller_text_position(buf, off, &line, &column);
        ives_err_set(err, "%s: not JSON: unexpected content after the top-level value at "
                     "line %d, column %d (byte offset %zu)", path, line, column, off);
        goto out_free_json;
    }

    struct controller_gains parsed;
    memset(&parsed, 0, sizeof parsed);
    parsed.gamma = NAN;
    parsed.tau_max_ms = NAN;
    parsed.eta = NAN;
    parsed.rho = NAN;
    parsed.solver_status = -1;
    parsed.solver_rel_gap = NAN;
    if (controller_parse_gains(path, root, &parsed, err) != 0)
        goto out_free_json;
    *g = parsed;
    rc = 0;
out_free_json:
    cJSON_Delete(root);
out_free_buf:
    free(buf);
    return rc;
}

/* ------------------------------------------------------------- delay line */

/* delay_steps + 1 slots: the newest sample is written first, then the slot
 * delay_steps behind it is read, so delay_steps = 0 returns the new sample. */
struct controller_delay {
    int delay_steps;
    int head;        /* slot the next push writes */
    double *slots;   /* (delay_steps + 1) x IVES_NSTATE22, zero-initialised */
};

int controller_delay_create(struct controller_delay **out, int delay_steps, struct ives_err *err)
{
    if (!out)
        return ives_err_set(err, "controller_delay_create: NULL output pointer");
    *out = NULL;
    if (delay_steps < 0 || delay_steps > CONTROLLER_DELAY_MAX_STEPS)
        return ives_err_set(err, "delay line: delay_steps = %d, must be in 0..%d",
                            delay_steps, CONTROLLER_DELAY_MAX_STEPS);
    struct controller_delay *d = calloc(1, sizeof *d);
    if (!d)
        return ives_err_set(err, "delay line: out of memory");
    d->delay_steps = delay_steps;
    d->head = 0;
    /* calloc's zeros are the plant's equilibrium: x = 0 for t < 0. */
    d->slots = calloc((size_t)delay_steps + 1, sizeof(double) * IVES_NSTATE22);
    if (!d->slots) {
        ives_err_set(err, "delay line: out of memory for %d samples", delay_steps + 1);
        goto out_free_line;
    }
    *out = d;
    return 0;
out_free_line:
    free(d);
    return -1;
}

void controller_delay_free(struct controller_delay *d)
{
    if (!d)
        return;
    free(d->slots);
    free(d);
}

/* The sample the next push of x will return, without changing the line. */
static const double *controller_delay_peek(const struct controller_delay *d, const double x[IVES_NSTATE22])
{
    if (d->delay_steps == 0)
        return x;
    int oldest = d->head + 1 == d->delay_steps + 1 ? 0 : d->head + 1;
    return d->slots + (size_t)oldest * IVES_NSTATE22;
}

const double *controller_delay_push(struct controller_delay *d, const double x[IVES_NSTATE22])
{
    int nslots = d->delay_steps + 1;
    memcpy(d->slots + (size_t)d->head * IVES_NSTATE22, x, sizeof(double) * IVES_NSTATE22);
    int oldest = d->head + 1 == nslots ? 0 : d->head + 1;
    const double *delayed = d->slots + (size_t)(d->delay_steps == 0 ? d->head : oldest)
                                           * IVES_NSTATE22;
    d->head = oldest;
    return delayed;
}

/* ------------------------------------------------------------- controller */

double controller_saturate(double u, double u_max)
{
    if (u > u_max)
        return u_max;
    if (u < -u_max)
        return -u_max;
    return u;
}

struct controller_model {
    double k[IVES_NSTATE22];
    double u_max_n;
    double period_s;
    int64_t period_ns;
    int delay_steps;
    struct controller_delay *delay;
    int have_previous_input;
    int64_t previous_input_ns;
};

int controller_model_create(struct controller_model **out, const struct controller_gains *g,
                            double tau_s, double period_s, double u_max_n,
                            struct ives_err *err)
{
    if (!out || !g)
        return ives_err_set(err, "controller_model_create: NULL output or gains");
    *out = NULL;
    for (int i = 0; i < IVES_NSTATE22; i++) {
        if (!ives_finite(g->k[i]))
            return ives_err_set(err, "controller: gains '%s': K[%d] (gain on %s) is not finite",
                                g->name, i, controller_state_names[i]);
    }
    if (!ives_finite(period_s) || !(period_s > 0.0))
        return ives_err_set(err, "controller: period (controller.period_steps x run.exchange_us) = %g ms, "
                            "must be finite and > 0",
                            period_s * 1e3);
    double period_ns_real = period_s * 1e9;
    if (period_ns_real > 1e15 || period_ns_real < 0.5)
        return ives_err_set(err, "controller: period (controller.period_steps x run.exchange_us) = %g ms "
                            "is outside 1 ns .. 1e6 s",
                            period_s * 1e3);
    int64_t period_ns = (int64_t)llround(period_ns_real);
    if (fabs(period_ns_real - (double)period_ns) > 1e-6 * period_ns_real)
        return ives_err_set(err, "controller: period = %.12g ms is not a whole number of "
                            "nanoseconds", period_s * 1e3);
    if (!ives_finite(tau_s) || !(tau_s >= 0.0))
        return ives_err_set(err, "controller.tau_ms = %g, must be finite and >= 0", tau_s * 1e3);
    if (!ives_finite(u_max_n) || !(u_max_n > 0.0))
        return ives_err_set(err, "controller.u_max_n = %g, must be finite and > 0", u_max_n);

    double ratio = tau_s / period_s;
    if (ratio > (double)CONTROLLER_DELAY_MAX_STEPS + 0.5)
        return ives_err_set(err, "controller.tau_ms = %g is more than %d controller periods "
                            "of %g ms", tau_s * 1e3, CONTROLLER_DELAY_MAX_STEPS, period_s * 1e3);
    double steps = round(ratio);
    /* The delay is realised in whole controller calls, so a fractional tau
     * would silently become a different delay. */
    if (fabs(tau_s - steps * period_s) > 1e-9 * fmax(tau_s, period_s))
        return ives_err_set(err, "controller.tau_ms = %g is not a whole multiple of the "
                            "controller period %g ms", tau_s * 1e3, period_s * 1e3);

    struct controller_model *c = calloc(1, sizeof *c);
    if (!c)
        return ives_err_set(err, "controller: out of memory");
    memcpy(c->k, g->k, sizeof c->k);
    c->u_max_n = u_max_n;
    c->period_s = period_s;
    c->period_ns = period_ns;
    c->delay_steps = (int)steps;
    if (controller_delay_create(&c->delay, c->delay_steps, err) != 0) {
        ives_err_prefix(err, "controller.tau_ms = %g: ", tau_s * 1e3);
        goto out_free_model;
    }
    *out = c;
    return 0;
out_free_model:
    free(c);
    return -1;
}

void controller_model_free(struct controller_model *c)
{
    if (!c)
        return;
    controller_delay_free(c->delay);
    free(c);
}

int controller_model_delay_steps(const struct controller_model *c)
{
    return c->delay_steps;
}

int controller_step(struct controller_model *c, const struct ives_plant_state *in,
                    int64_t t_out_ns, struct ives_control *out, struct ives_err *err)
{
    if (!c || !in || !out)
        return ives_err_set(err, "controller_step: NULL argument");
    for (int i = 0; i < IVES_NSTATE22; i++) {
        if (!ives_finite(in->x22[i]))
            return ives_err_set(err, "controller: plant state x22[%d] (%s) stamped %lld ns "
                                "is not finite (%g)", i, controller_state_names[i],
                                (long long)in->t_ns, in->x22[i]);
    }
    if (t_out_ns <= in->t_ns)
        return ives_err_set(err, "controller: output stamp %lld ns is not later than the "
                            "input stamp %lld ns (exchange rule: output at t_n + P)",
                            (long long)t_out_ns, (long long)in->t_ns);
    if (c->have_previous_input) {
        int64_t prev = c->previous_input_ns;
        if (prev > INT64_MAX - c->period_ns || in->t_ns != prev + c->period_ns)
            return ives_err_set(err, "controller: input stamped %lld ns after one stamped "
                                "%lld ns; expected exactly one controller period (%lld ns) "
                                "later, because the delay tau is counted in calls",
                                (long long)in->t_ns, (long long)prev,
                                (long long)c->period_ns);
    }

    /* Evaluated before the push so that a failure leaves the line untouched. */
    const double *x = controller_delay_peek(c->delay, in->x22);
    double u_raw = 0.0;
    for (int i = 0; i < IVES_NSTATE22; i++)
        u_raw += c->k[i] * x[i];
    if (!ives_finite(u_raw))
        return ives_err_set(err, "controller: K x overflowed (%g) for the state delayed to "
                            "%lld ns", u_raw,
                            (long long)(in->t_ns - (int64_t)c->delay_steps * c->period_ns));

    controller_delay_push(c->delay, in->x22);
    c->have_previous_input = 1;
    c->previous_input_ns = in->t_ns;
    out->t_ns = t_out_ns;
    out->u_raw_n = u_raw;
    out->u_n = controller_saturate(u_raw, c->u_max_n);
    return 0;
}
