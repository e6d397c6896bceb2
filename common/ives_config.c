/*
 * ives_config: the table-driven INI engine behind every scenario key
 * (see ives_config.h). Its own line reader splits the text into
 * section/key/value, whole lines of up to CFG_LINE_MAX bytes, and this
 * module types, range-checks and stores each value; every message names the
 * line.
 */
#include "ives_config.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "ives_file.h"
#include "ives_num.h"

struct cfg_parse_ctx {
    const struct cfg_table *t;
    void *base;
    struct cfg_origin *origins;
    const char *path;     /* the file's name, in messages */
    const char *dir;      /* folder of the file, for relative paths */
    int line;             /* line being parsed, from 1 */
    bool *seen;           /* keys set by this file */
    struct ives_err *err;
    bool continuation;    /* the line is indented: it continues the previous value */
    int last_key;         /* the key of the previous value, -1 if none */
    int key_line;         /* the line where that value began */
    int pending;          /* a list whose line ended with a comma, -1 if none */
    int pending_line;
    char value[CFG_PATH_MAX]; /* that value's text, continuations included */
    char section[CFG_LINE_MAX + 1];
    char prev_name[CFG_LINE_MAX + 1]; /* the key an indented line continues ("" after a section) */
    char buf[CFG_LINE_MAX + 1];       /* the line being parsed */
};

/* Index of a key, or -1. */
static int cfg_find(const struct cfg_table *t, const char *section, const char *name)
{
    for (size_t i = 0; i < t->count; i++)
        if (strcmp(t->keys[i].section, section) == 0 && strcmp(t->keys[i].name, name) == 0)
            return (int)i;
    return -1;
}

static bool cfg_section_exists(const struct cfg_table *t, const char *section)
{
    for (size_t i = 0; i < t->count; i++)
        if (strcmp(t->keys[i].section, section) == 0)
            return true;
    return false;
}

static const char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    char *e = s + strlen(s);
    while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r' || e[-1] == '\n'))
        *--e = '\0';
    return s;
}

static int parse_int(const char *text, long *out, const char **why)
{
    char *end = NULL;
    if (*text == '\0') {
        *why = "is empty";
        return -1;
    }
    errno = 0;
    long v = strtol(text, &end, 10);
    if (end == text || *end != '\0') {
        *why = "is not an integer";
        return -1;
    }
    if (errno == ERANGE || v > INT_MAX || v < INT_MIN) {
        *why = "is out of the integer range";
        return -1;
    }
    *out = v;
    return 0;
}

static int check_range(const struct cfg_key *k, double v, const char *where, const char *text,
                       struct ives_err *err)
{
    const char *sep = k->unit[0] ? " " : "";
    if (v < k->min)
        return ives_err_set(err, "%s: value '%s' is below the minimum %g%s%s", where, text,
                            k->min, sep, k->unit);
    if (v > k->max)
        return ives_err_set(err, "%s: value '%s' is above the maximum %g%s%s", where, text,
                            k->max, sep, k->unit);
    return 0;
}

/* strtok_r would skip an empty item ("1,,2"): refuse it instead. */
static int list_check_items(const char *value, const char *where, struct ives_err *err)
{
    for (const char *c = value; *c; c++) {
        const char *n = c + 1;
        while (*n == ' ' || *n == '\t')
            n++;
        if (*c == ',' && (*n == ',' || *n == '\0'))
            return ives_err_set(err, "%s: empty item in the list '%s'", where, value);
    }
    const char *first = value;
    while (*first == ' ' || *first == '\t')
        first++;
    if (*first == ',')
        return ives_err_set(err, "%s: empty item in the list '%s'", where, value);
    return 0;
}

/* Relative paths resolve against dir (the file's folder; NULL or "": as given). */
static int resolve_path(char *dst, const char *value, const char *dir, const char *where, struct ives_err *err)
{
    if (value[0] != '\0' && value[0] != '/' && dir && dir[0]) {
        int n = snprintf(dst, CFG_PATH_MAX, "%s/%s", dir, value);
        if (n < 0 || n >= CFG_PATH_MAX)
            return ives_err_set(err, "%s: path is too long", where);
    } else {
        memcpy(dst, value, strlen(value) + 1);
    }
    return 0;
}

/* "x:path, x:path" into a struct cfg_keyed_paths, x in [min, max] and
 * strictly ascending. */
static int cfg_store_keyed_paths(const struct cfg_key *k, char *field, const char *value, const char *dir,
                                 const char *where, struct ives_err *err)
{
    struct cfg_keyed_paths *kp = malloc(sizeof *kp);
    if (!kp)
        return ives_err_set(err, "%s: out of memory", where);
    memset(kp, 0, sizeof *kp);
    char list[CFG_PATH_MAX];
    memcpy(list, value, strlen(value) + 1);
    int rc = -1;
    const char *why = NULL;
    if (list_check_items(value, where, err) < 0)
        goto out_free_list;
    char *save = NULL;
    for (char *tok = strtok_r(list, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        char *colon = strchr(tok, ':');
        if (kp->count >= CFG_KEYED_MAX) {
            ives_err_set(err, "%s: more than %d items", where, CFG_KEYED_MAX);
            goto out_free_list;
        }
        if (!colon) {
            ives_err_set(err, "%s: item '%s' is not NUMBER:PATH", where, trim(tok));
            goto out_free_list;
        }
        *colon = '\0';
        const char *num = trim(tok), *path = trim(colon + 1);
        double x;
        if (ives_num_parse(num, &x, &why) < 0) {
            ives_err_set(err, "%s: item '%s:%s': '%s' %s", where, num, path, num, why);
            goto out_free_list;
        }
        if (check_range(k, x, where, num, err) < 0)
            goto out_free_list;
        if (kp->count > 0 && !(x > kp->key[kp->count - 1])) {
            ives_err_set(err, "%s: item '%s:%s': %g is not above the previous item's %g (the list is ascending)",
                         where, num, path, x, kp->key[kp->count - 1]);
            goto out_free_list;
        }
        if (path[0] == '\0') {
            ives_err_set(err, "%s: item '%s:': the path is empty", where, num);
            goto out_free_list;
        }
        kp->key[kp->count] = x;
        if (resolve_path(kp->path[kp->count], path, dir, where, err) < 0)
            goto out_free_list;
        kp->count++;
    }
    memcpy(field, kp, sizeof *kp);
    rc = 0;
out_free_list:
    free(kp);
    return rc;
}

/* Stores `value` into key k. `dir` resolves relative paths (NULL: as given). */
static int cfg_store(const struct cfg_key *k, void *base, const char *value_in,
                     const char *dir, const char *where, struct ives_err *err)
{
    char buf[CFG_PATH_MAX];
    if (strlen(value_in) >= sizeof buf)
        return ives_err_set(err, "%s: value is longer than %zu characters", where, sizeof buf - 1);
    memcpy(buf, value_in, strlen(value_in) + 1);
    const char *value = trim(buf);
    char *field = (char *)base + k->offset;
    const char *why = NULL;

    switch (k->type) {
    case CFG_DOUBLE: {
        double v;
        if (ives_num_parse(value, &v, &why) < 0)
            return ives_err_set(err, "%s: value '%s' %s", where, value, why);
        if (check_range(k, v, where, value, err) < 0)
            return -1;
        memcpy(field, &v, sizeof v);
        return 0;
    }
    case CFG_INT: {
        long v;
        if (parse_int(value, &v, &why) < 0)
            return ives_err_set(err, "%s: value '%s' %s", where, value, why);
        if (check_range(k, (double)v, where, value, err) < 0)
            return -1;
        int iv = (int)v;
        memcpy(field, &iv, sizeof iv);
        return 0;
    }
    case CFG_BOOL: {
        static const char *const yes[] = {"true", "yes", "on", "1"};
        static const char *const no[] = {"false", "no", "off", "0"};
        for (size_t i = 0; i < 4; i++) {
            if (strcasecmp(value, yes[i]) == 0 || strcasecmp(value, no[i]) == 0) {
                bool b = strcasecmp(value, yes[i]) == 0;
                memcpy(field, &b, sizeof b);
                return 0;
            }
        }
        return ives_err_set(err, "%s: value '%s' is not a boolean (true or false)", where, value);
    }
    case CFG_ENUM: {
        for (int i = 0; k->names[i]; i++) {
            if (strcmp(value, k->names[i]) == 0) {
                memcpy(field, &i, sizeof i);
                return 0;
            }
        }
        char choices[256] = "";
        for (int i = 0; k->names[i]; i++) {
            strncat(choices, i ? ", " : "", sizeof choices - strlen(choices) - 1);
            strncat(choices, k->names[i], sizeof choices - strlen(choices) - 1);
        }
        return ives_err_set(err, "%s: value '%s' is not one of: %s", where, value, choices);
    }
    case CFG_PATH:
        return resolve_path(field, value, dir, where, err);
    case CFG_STRING:
        memcpy(field, value, strlen(value) + 1);
        return 0;
    case CFG_KEYED_PATHS:
        return cfg_store_keyed_paths(k, field, value, dir, where, err);
    case CFG_DOUBLE_LIST:
    case CFG_INT_LIST: {
        struct cfg_double_list dl = {0};
        struct cfg_int_list il = {0};
        char *save = NULL;
        char list[CFG_PATH_MAX];
        memcpy(list, value, strlen(value) + 1);
        if (list_check_items(value, where, err) < 0)
            return -1;
        for (char *tok = strtok_r(list, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
            const char *item = trim(tok);
            int count = k->type == CFG_DOUBLE_LIST ? dl.count : il.count;
            if (count >= CFG_LIST_MAX)
                return ives_err_set(err, "%s: more than %d items", where, CFG_LIST_MAX);
            if (k->type == CFG_DOUBLE_LIST) {
                double v;
                if (ives_num_parse(item, &v, &why) < 0)
                    return ives_err_set(err, "%s: item '%s' %s", where, item, why);
                if (check_range(k, v, where, item, err) < 0)
                    return -1;
                dl.v[dl.count++] = v;
            } else {
                long v;
                if (parse_int(item, &v, &why) < 0)
                    return ives_err_set(err, "%s: item '%s' %s", where, item, why);
                if (check_range(k, (double)v, where, item, err) < 0)
                    return -1;
                il.v[il.count++] = (int)v;
            }
        }
        if (k->type == CFG_DOUBLE_LIST)
            memcpy(field, &dl, sizeof dl);
        else
            memcpy(field, &il, sizeof il);
        return 0;
    }
    }
    return ives_err_set(err, "%s: internal error: unknown key type", where);
}

int cfg_set_defaults(const struct cfg_table *t, void *base, struct cfg_origin *origins,
                     struct ives_err *err)
{
    for (size_t i = 0; i < t->count; i++) {
        const struct cfg_key *k = &t->keys[i];
        char text[64];
        const char *value = k->def_str;
        if (k->type == CFG_DOUBLE || k->type == CFG_INT) {
            snprintf(text, sizeof text, "%.17g", k->def);
            value = text;
        } else if (k->type == CFG_BOOL) {
            value = k->def != 0.0 ? "true" : "false";
        }
        char where[160];
        snprintf(where, sizeof where, "default of '%s.%s'", k->section, k->name);
        if (cfg_store(k, base, value ? value : "", NULL, where, err) < 0)
            return -1;
        snprintf(origins[i].where, sizeof origins[i].where, "default");
    }
    return 0;
}

/* A list's text so far (c->value): stored, or, when it ends with a comma,
 * left pending for the indented line that continues it. */
static int cfg_store_list_line(struct cfg_parse_ctx *c, int i, const char *where)
{
    size_t n = strlen(c->value);
    if (n > 0 && c->value[n - 1] == ',') {
        c->pending = i;
        c->pending_line = c->line;
        return 0;
    }
    c->pending = -1;
    if (cfg_store(&c->t->keys[i], c->base, c->value, c->dir, where, c->err) < 0)
        return -1;
    snprintf(c->origins[i].where, sizeof c->origins[i].where, "%s:%d", c->path, c->key_line);
    return 0;
}

/* A list that ended with a comma and was not continued is an error. */
static int cfg_pending_list(struct cfg_parse_ctx *c)
{
    if (c->pending < 0)
        return 0;
    const struct cfg_key *k = &c->t->keys[c->pending];
    return ives_err_set(c->err, "%s:%d: key '%s.%s': the list ends with a comma, and no indented line "
                        "continues it", c->path, c->pending_line, k->section, k->name);
}

/* One "key = value" (or the continuation of the previous key's value). */
static int cfg_key_value(struct cfg_parse_ctx *c, const char *section, const char *name, const char *value)
{
    char where[CFG_PATH_MAX + 200];
    /* a list left open by a comma must be continued by this very line */
    if (c->pending >= 0 && !(c->continuation && cfg_find(c->t, section, name) == c->pending))
        return cfg_pending_list(c);
    if (section[0] == '\0')
        return ives_err_set(c->err, "%s:%d: key '%s' appears before any [section]", c->path, c->line, name);
    if (!cfg_section_exists(c->t, section))
        return ives_err_set(c->err, "%s:%d: unknown section [%s]", c->path, c->line, section);
    int i = cfg_find(c->t, section, name);
    if (i < 0)
        return ives_err_set(c->err, "%s:%d: key '%s.%s': unknown key", c->path, c->line, section, name);
    snprintf(where, sizeof where, "%s:%d: key '%s.%s'", c->path, c->line, section, name);
    if (strlen(value) >= sizeof c->value)
        return ives_err_set(c->err, "%s: value is longer than %zu characters", where, sizeof c->value - 1);
    enum cfg_type type = c->t->keys[i].type;
    bool is_list = type == CFG_DOUBLE_LIST || type == CFG_INT_LIST || type == CFG_KEYED_PATHS;
    if (c->seen[i] && c->continuation && i == c->last_key && is_list) {
        /* an indented line continues a list: its items are appended (the
         * line break separates them, or the comma that ended the line) */
        size_t used = strlen(c->value);
        bool comma = used > 0 && c->value[used - 1] == ',';
        int n = snprintf(c->value + used, sizeof c->value - used, "%s%s", comma ? " " : ", ", value);
        if (n < 0 || (size_t)n >= sizeof c->value - used)
            return ives_err_set(c->err, "%s: the list is longer than %zu characters", where, sizeof c->value - 1);
        return cfg_store_list_line(c, i, where);
    }
    if (c->seen[i]) {
        if (c->continuation)
            return ives_err_set(c->err, "%s: an indented line continues the previous value, and only a list "
                                "can be continued", where);
        return ives_err_set(c->err, "%s: set twice", where);
    }
    c->seen[i] = true;
    c->last_key = i;
    c->key_line = c->line;
    memcpy(c->value, value, strlen(value) + 1);
    if (is_list)
        return cfg_store_list_line(c, i, where);
    if (cfg_store(&c->t->keys[i], c->base, value, c->dir, where, c->err) < 0)
        return -1;
    snprintf(c->origins[i].where, sizeof c->origins[i].where, "%s:%d", c->path, c->line);
    return 0;
}

static bool cfg_space(char ch)
{
    return isspace((unsigned char)ch) != 0;
}

/* Strips trailing white space of [s, end) in place. */
static char *cfg_rstrip(char *s, char *end)
{
    while (end > s && cfg_space(end[-1]))
        *--end = '\0';
    return s;
}

/* The first of chars (NULL: none) or of an inline comment (';' after
 * white space), or the string's end. */
static char *cfg_find_or_comment(char *s, const char *chars)
{
    bool was_space = false;
    while (*s && !(chars && strchr(chars, *s)) && !(was_space && *s == ';')) {
        was_space = cfg_space(*s);
        s++;
    }
    return s;
}

static int cfg_malformed(struct cfg_parse_ctx *c)
{
    if (c->pending >= 0)
        return cfg_pending_list(c);
    return ives_err_set(c->err, "%s:%d: malformed line (expected [section], key = value, or a comment)",
                        c->path, c->line);
}

/*
 * One line, NUL-terminated without its newline. The syntax is the one the
 * scenario files were written for (inih's, as Debian builds it): comments
 * start with ';' or '#', an inline comment with ';' after white space,
 * "key = value" or "key: value", and a line that starts with white space
 * continues the previous key's value.
 */
static int cfg_line(struct cfg_parse_ctx *c, char *line, size_t len)
{
    char *start = line;
    if (c->line == 1 && len >= 3 && memcmp(line, "\xEF\xBB\xBF", 3) == 0)
        start += 3; /* a UTF-8 byte order mark */
    while (*start && cfg_space(*start))
        start++;
    cfg_rstrip(start, line + len);
    if (*start == '\0' || *start == ';' || *start == '#')
        return 0;
    c->continuation = start > line && c->prev_name[0] != '\0';
    if (c->continuation) {
        *cfg_find_or_comment(start, NULL) = '\0';
        cfg_rstrip(start, start + strlen(start));
        return cfg_key_value(c, c->section, c->prev_name, start);
    }
    if (*start == '[') {
        char *end = cfg_find_or_comment(start + 1, "]");
        if (*end != ']')
            return cfg_malformed(c);
        if (c->pending >= 0)
            return cfg_pending_list(c);
        *end = '\0';
        memcpy(c->section, start + 1, strlen(start + 1) + 1);
        c->prev_name[0] = '\0';
        return 0;
    }
    char *end = cfg_find_or_comment(start, "=:");
    if (*end != '=' && *end != ':')
        return cfg_malformed(c);
    *end = '\0';
    char *name = cfg_rstrip(start, end);
    char *value = end + 1;
    char *vend = cfg_find_or_comment(value, NULL);
    *vend = '\0';
    while (*value && cfg_space(*value))
        value++;
    cfg_rstrip(value, vend);
    memcpy(c->prev_name, name, strlen(name) + 1);
    return cfg_key_value(c, c->section, name, value);
}

int cfg_parse_text(const struct cfg_table *t, void *base, struct cfg_origin *origins, const char *name,
                   const char *dir, const char *text, size_t len, struct ives_err *err)
{
    int rc = -1;
    struct cfg_parse_ctx *c = calloc(1, sizeof *c);
    bool *seen = calloc(t->count ? t->count : 1, sizeof *seen);
    if (!c || !seen) {
        ives_err_set(err, "%s: out of memory", name);
        goto out_free_ctx;
    }
    *c = (struct cfg_parse_ctx){
        .t = t, .base = base, .origins = origins, .path = name, .dir = dir ? dir : "",
        .seen = seen, .err = err, .last_key = -1, .pending = -1,
    };
    size_t pos = 0;
    while (pos < len) {
        const char *nl = memchr(text + pos, '\n', len - pos);
        size_t n = nl ? (size_t)(nl - (text + pos)) : len - pos;
        c->line++;
        if (n > CFG_LINE_MAX) {
            ives_err_set(err, "%s:%d: line longer than %d characters (continue a list on indented lines)",
                         name, c->line, CFG_LINE_MAX);
            goto out_free_ctx;
        }
        const char *nul = memchr(text + pos, '\0', n);
        if (nul) {
            ives_err_set(err, "%s:%d: a NUL byte at column %d: a scenario is text", name, c->line,
                         (int)(nul - (text + pos)) + 1);
            goto out_free_ctx;
        }
        memcpy(c->buf, text + pos, n);
        c->buf[n] = '\0';
        if (cfg_line(c, c->buf, n) < 0)
            goto out_free_ctx;
        pos += n + (nl ? 1 : 0);
    }
    if (cfg_pending_list(c) < 0)
        goto out_free_ctx;
    rc = 0;
out_free_ctx:
    free(seen);
    free(c);
    return rc;
}

int cfg_parse_file(const struct cfg_table *t, void *base, struct cfg_origin *origins,
                   const char *path, struct ives_err *err)
{
    char dir[CFG_PATH_MAX];
    const char *slash = strrchr(path, '/');
    if (slash) {
        size_t n = (size_t)(slash - path);
        if (n >= sizeof dir)
            return ives_err_set(err, "%s: path is too long", path);
        memcpy(dir, path, n);
        dir[n] = '\0';
        if (n == 0)
            strcpy(dir, "/");
    } else {
        dir[0] = '\0';
    }
    char *text = NULL;
    size_t len = 0;
    if (ives_file_read_input(path, NULL, CFG_FILE_MAX, &text, &len, err) < 0)
        return -1;
    int rc = cfg_parse_text(t, base, origins, path, dir, text, len, err);
    free(text);
    return rc;
}

int cfg_parse_override(const struct cfg_table *t, void *base, struct cfg_origin *origins,
                       const char *assignment, struct ives_err *err)
{
    const char *eq = strchr(assignment, '=');
    const char *dot = strchr(assignment, '.');
    if (!eq || !dot || dot > eq)
        return ives_err_set(err, "--set %s: expected section.key=value", assignment);
    char section[128], name[128];
    size_t ls = (size_t)(dot - assignment), ln = (size_t)(eq - dot - 1);
    if (ls == 0 || ln == 0 || ls >= sizeof section || ln >= sizeof name)
        return ives_err_set(err, "--set %s: expected section.key=value", assignment);
    memcpy(section, assignment, ls);
    section[ls] = '\0';
    memcpy(name, dot + 1, ln);
    name[ln] = '\0';
    if (!cfg_section_exists(t, section))
        return ives_err_set(err, "--set %s: unknown section [%s]", assignment, section);
    int i = cfg_find(t, section, name);
    if (i < 0)
        return ives_err_set(err, "--set %s: key '%s.%s': unknown key", assignment, section, name);
    char where[CFG_PATH_MAX + 200];
    snprintf(where, sizeof where, "--set key '%s.%s'", section, name);
    if (cfg_store(&t->keys[i], base, eq + 1, NULL, where, err) < 0)
        return -1;
    snprintf(origins[i].where, sizeof origins[i].where, "--set");
    return 0;
}

const char *cfg_where(const struct cfg_table *t, const struct cfg_origin *origins,
                      const char *section, const char *name)
{
    static _Thread_local char buf[CFG_PATH_MAX + 256];
    int i = cfg_find(t, section, name);
    if (i < 0) {
        snprintf(buf, sizeof buf, "key '%s.%s'", section, name);
    } else if (strcmp(origins[i].where, "default") == 0) {
        snprintf(buf, sizeof buf, "key '%s.%s' (default)", section, name);
    } else if (strcmp(origins[i].where, "--set") == 0) {
        snprintf(buf, sizeof buf, "--set key '%s.%s'", section, name);
    } else {
        snprintf(buf, sizeof buf, "%s: key '%s.%s'", origins[i].where, section, name);
    }
    return buf;
}

void cfg_dump(const struct cfg_table *t, const void *base, const struct cfg_origin *origins,
              FILE *out)
{
    const char *section = "";
    for (size_t i = 0; i < t->count; i++) {
        const struct cfg_key *k = &t->keys[i];
        const char *field = (const char *)base + k->offset;
        if (strcmp(section, k->section) != 0) {
            section = k->section;
            fprintf(out, "\n[%s]\n", section);
        }
        fprintf(out, "%s = ", k->name);
        switch (k->type) {
        case CFG_DOUBLE: {
            double v;
            memcpy(&v, field, sizeof v);
            fprintf(out, "%.17g", v);
            break;
        }
        case CFG_INT: {
            int v;
            memcpy(&v, field, sizeof v);
            fprintf(out, "%d", v);
            break;
        }
        case CFG_BOOL: {
            bool v;
            memcpy(&v, field, sizeof v);
            fprintf(out, "%s", v ? "true" : "false");
            break;
        }
        case CFG_ENUM: {
            int v;
            memcpy(&v, field, sizeof v);
            fprintf(out, "%s", k->names[v]);
            break;
        }
        case CFG_PATH:
        case CFG_STRING:
            fprintf(out, "%s", field);
            break;
        case CFG_DOUBLE_LIST: {
            struct cfg_double_list l;
            memcpy(&l, field, sizeof l);
            for (int j = 0; j < l.count; j++)
                fprintf(out, "%s%.17g", j ? ", " : "", l.v[j]);
            break;
        }
        case CFG_INT_LIST: {
            struct cfg_int_list l;
            memcpy(&l, field, sizeof l);
            for (int j = 0; j < l.count; j++)
                fprintf(out, "%s%d", j ? ", " : "", l.v[j]);
            break;
        }
        case CFG_KEYED_PATHS: {
            const struct cfg_keyed_paths *l = (const struct cfg_keyed_paths *)(const void *)field;
            for (int j = 0; j < l->count; j++)
                fprintf(out, "%s%.17g:%s", j ? ", " : "", l->key[j], l->path[j]);
            break;
        }
        }
        fprintf(out, "    ; %s%s%s\n", k->unit[0] ? k->unit : "", k->unit[0] ? ", " : "",
                origins ? origins[i].where : "");
    }
}
