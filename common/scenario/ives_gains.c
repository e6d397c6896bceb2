/*
 * ives_gains: reading and validating gains files (ives_gains.h). Every error
 * names the file and the key, or the line and column of a JSON syntax error.
 */
#include "ives_gains.h"

#include "ives_file.h"

#include <cjson/cJSON.h>
#include <limits.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *gains_json_type(const cJSON *item)
{
    if (cJSON_IsNumber(item)) return "number";
    if (cJSON_IsString(item)) return "string";
    if (cJSON_IsArray(item)) return "array";
    if (cJSON_IsObject(item)) return "object";
    if (cJSON_IsBool(item)) return "boolean";
    if (cJSON_IsNull(item)) return "null";
    return "unknown value";
}

/* Line and column (both from 1) of byte `offset` in buf. */
static void gains_text_position(const char *buf, size_t offset, int *line, int *column)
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

static int gains_is_json_space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

static int gains_parse_number(const char *path, const cJSON *item,
                                            const char *key, double *value,
                                            struct ives_err *err)
{
    if (!cJSON_IsNumber(item))
        return ives_err_set(err, "%s: key '%s': is a %s, expected a number",
                            path, key, gains_json_type(item));
    if (!ives_finite(item->valuedouble))
        return ives_err_set(err, "%s: key '%s': is not finite (%g); a literal beyond "
                            "+-1.8e308 overflows a double", path, key, item->valuedouble);
    *value = item->valuedouble;
    return 0;
}

static int gains_parse_k(const char *path, const cJSON *item, double k[IVES_NSTATE22],
                         struct ives_err *err)
{
    if (!cJSON_IsArray(item))
        return ives_err_set(err, "%s: key 'K': is a %s, expected an array of %d numbers "
                            "(eq. 22 state order)", path, gains_json_type(item),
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
                                path, i, ives_state22_name(i), gains_json_type(e));
        if (!ives_finite(e->valuedouble))
            return ives_err_set(err, "%s: key 'K'[%d] (gain on %s): is not finite (%g); a "
                                "literal beyond +-1.8e308 overflows a double",
                                path, i, ives_state22_name(i), e->valuedouble);
        k[i] = e->valuedouble;
        i++;
    }
    return 0;
}

/* The solver record ives-synth writes: {"name", "status", "status_text",
 * "rel_gap", "primal_obj", "dual_obj"}; only status and rel_gap are kept. */
static int gains_parse_solver(const char *path, const cJSON *obj, struct controller_gains *g,
                              struct ives_err *err)
{
    if (!cJSON_IsObject(obj))
        return ives_err_set(err, "%s: key 'solver': is a %s, expected an object", path,
                            gains_json_type(obj));
    const cJSON *item;
    cJSON_ArrayForEach(item, obj) {
        const char *key = item->string ? item->string : "";
        if (strcmp(key, "name") == 0 || strcmp(key, "status_text") == 0) {
            if (!cJSON_IsString(item))
                return ives_err_set(err, "%s: key 'solver.%s': expected a string", path, key);
        } else if (strcmp(key, "status") == 0) {
            /* range first: converting a double beyond int (or inf) to int is undefined */
            if (!cJSON_IsNumber(item) || !(item->valuedouble >= INT_MIN && item->valuedouble <= INT_MAX) ||
                item->valuedouble != floor(item->valuedouble))
                return ives_err_set(err, "%s: key 'solver.status': expected an integer", path);
            g->solver_status = (int)item->valuedouble;
        } else if (strcmp(key, "rel_gap") == 0 || strcmp(key, "primal_obj") == 0 ||
                   strcmp(key, "dual_obj") == 0) {
            double v = NAN;
            if (gains_parse_number(path, item, key, &v, err) != 0)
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

static int gains_parse(const char *path, const cJSON *root,
                                  struct controller_gains *g, struct ives_err *err)
{
    if (!cJSON_IsObject(root))
        return ives_err_set(err, "%s: top level is a %s, expected a JSON object with keys "
                            "'name' and 'K'", path, gains_json_type(root));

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
                                    path, gains_json_type(item));
            size_t len = strlen(item->valuestring);
            if (len == 0)
                return ives_err_set(err, "%s: key 'name': is empty", path);
            if (len >= CONTROLLER_NAME_MAX)
                return ives_err_set(err, "%s: key 'name': is %zu characters long, at most "
                                    "%d allowed", path, len, CONTROLLER_NAME_MAX - 1);
            memcpy(g->name, item->valuestring, len + 1);
        } else if (seen == &seen_k) {
            if (gains_parse_k(path, item, g->k, err) != 0)
                return -1;
        } else if (seen == &seen_gamma) {
            if (gains_parse_number(path, item, "gamma", &g->gamma, err) != 0)
                return -1;
            if (!(g->gamma > 0.0))
                return ives_err_set(err, "%s: key 'gamma': is %g, must be > 0 (an H-infinity "
                                    "bound)", path, g->gamma);
        } else if (seen == &seen_tau) {
            if (gains_parse_number(path, item, "tau_max_ms", &g->tau_max_ms,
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
            if (gains_parse_number(path, item, key, dst, err) != 0)
                return -1;
            if (!(*dst > 0.0))
                return ives_err_set(err, "%s: key '%s': is %g, must be > 0", path, key, *dst);
        } else if (seen == &seen_solver) {
            if (gains_parse_solver(path, item, g, err) != 0)
                return -1;
        } else {
            if (!cJSON_IsString(item))
                return ives_err_set(err, "%s: key 'source': is a %s, expected a string",
                                    path, gains_json_type(item));
        }
    }
    if (!seen_name)
        return ives_err_set(err, "%s: missing required key 'name'", path);
    if (!seen_k)
        return ives_err_set(err, "%s: missing required key 'K' (%d gains, eq. 22 state order)",
                            path, IVES_NSTATE22);
    return 0;
}

int ives_gains_load(const char *path, struct controller_gains *g, struct ives_err *err)
{
    if (!path || !g)
        return ives_err_set(err, "ives_gains_load: NULL path or gains");
    char *buf = NULL;
    size_t len = 0;
    if (ives_file_read_input(path, "gains file", IVES_GAINS_FILE_MAX, &buf, &len, err) != 0)
        return -1;
    int rc = ives_gains_parse_text(path, buf, len, g, err);
    free(buf);
    return rc;
}

int ives_gains_parse_text(const char *path, const char *buf, size_t len, struct controller_gains *g,
                          struct ives_err *err)
{
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithLengthOpts(buf, len, &end, 0);
    if (!root) {
        size_t off = (end && end >= buf && (size_t)(end - buf) <= len) ? (size_t)(end - buf) : len;
        size_t first = 0;
        while (first < len && gains_is_json_space(buf[first]))
            first++;
        if (first == len) {
            ives_err_set(err, "%s: not JSON: the file is empty", path);
        } else {
            int line, column;
            gains_text_position(buf, off, &line, &column);
            ives_err_set(err, "%s: not JSON: parse error at line %d, column %d (byte offset %zu)",
                         path, line, column, off);
        }
        return -1;
    }
    int rc = -1;
    /* Parsing stops after the first value; anything but space after it is an error. */
    size_t off = (size_t)(end - buf);
    while (off < len && gains_is_json_space(buf[off]))
        off++;
    if (off < len) {
        int line, column;
        gains_text_position(buf, off, &line, &column);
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
    if (gains_parse(path, root, &parsed, err) != 0)
        goto out_free_json;
    *g = parsed;
    rc = 0;
out_free_json:
    cJSON_Delete(root);
    return rc;
}

/* A gains file for this scenario's plant: gains designed by ives-synth carry
 * the hash of their design model; the published presets carry none (they
 * come from the paper's model). */
static int gains_load_for_plant(const char *path, const char *hash, const char *key,
                                struct controller_gains *g, struct ives_err *err)
{
    if (ives_gains_load(path, g, err) < 0)
        return ives_err_prefix(err, "%s: ", key);
    if (g->plant_hash[0] && strcmp(g->plant_hash, hash) != 0)
        return ives_err_set(err, "%s: %s was designed for the plant %s, but this "
                            "scenario's plant is %s (the keys of ives_plant_hash differ: plant.*, "
                            "controller.u_max_n, z1_max_m, z2_max_m, tire.*, wheel.r_t, "
                            "run.speed_mps); run ives-synth on this scenario",
                            key, path, g->plant_hash, hash);
    return 0;
}

/* controller.gains_schedule's designs, into one scheduled controller. */
static int gains_load_schedule(const struct ives_scenario *s, const char *hash, struct controller_gains *g,
                               struct ives_err *err)
{
    const struct cfg_keyed_paths *kp = &s->controller.gains_schedule;
    memset(g, 0, sizeof *g);
    snprintf(g->name, sizeof g->name, "scheduled");
    g->gamma = g->tau_max_ms = g->eta = g->rho = g->solver_rel_gap = NAN;
    g->solver_status = -1;
    for (int i = 0; i < kp->count && i < CONTROLLER_SCHEDULE_MAX; i++) {
        struct controller_gains one;
        if (gains_load_for_plant(kp->path[i], hash, "controller.gains_schedule", &one, err) < 0)
            return -1;
        g->schedule_tau_ms[i] = kp->key[i];
        memcpy(g->schedule_k[i], one.k, sizeof one.k);
        g->n_schedule = i + 1;
    }
    /* K itself is the schedule at no extra delay (controller_model.h interpolates) */
    memcpy(g->k, g->schedule_k[0], sizeof g->k);
    return 0;
}

int ives_gains_load_cases(const struct ives_scenario *s, struct controller_gains gains[IVES_NCASES],
                          struct ives_err *err)
{
    memset(gains, 0, sizeof(struct controller_gains) * IVES_NCASES);
    char hash[IVES_PLANT_HASH_LEN];
    ives_plant_hash(s, hash);
    bool have_schedule = false;
    struct controller_gains sched;
    for (int c = 0; c < IVES_NCASES; c++) {
        char key[32];
        snprintf(key, sizeof key, "case%d.gains", c + 1);
        if (s->cases[c].gains[0]) {
            if (gains_load_for_plant(s->cases[c].gains, hash, key, &gains[c], err) < 0)
                return -1;
        } else if (s->cases[c].structure == PLANT_ASS_DVAS && s->controller.schedule == IVES_SCHEDULE_MEASURED) {
            if (!have_schedule && gains_load_schedule(s, hash, &sched, err) < 0)
                return -1;
            have_schedule = true;
            gains[c] = sched;
        }
    }
    return 0;
}
