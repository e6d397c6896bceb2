/*
 * ives_config: table-driven INI configuration. Each key is one row of a table:
 * section, name, type, default, minimum, maximum, unit. Values come from an
 * INI file (read by the module's own line reader: whole lines of up to
 * CFG_LINE_MAX bytes, no NUL byte) and from "section.key=value" overrides;
 * every error names the file and line (or the override), the key and the
 * reason.
 */
#ifndef IVES_CONFIG_H
#define IVES_CONFIG_H

#include <stddef.h>
#include <stdio.h>

#include "ives_err.h"

enum cfg_type {
    CFG_DOUBLE,      /* double */
    CFG_INT,         /* int */
    CFG_BOOL,        /* bool: true/false/yes/no/on/off/1/0 */
    CFG_ENUM,        /* int index into names[] */
    CFG_PATH,        /* char[CFG_PATH_MAX], resolved against the file's folder */
    CFG_STRING,      /* char[CFG_PATH_MAX] */
    CFG_DOUBLE_LIST, /* struct cfg_double_list */
    CFG_INT_LIST,    /* struct cfg_int_list */
    CFG_KEYED_PATHS, /* struct cfg_keyed_paths: "x:path, x:path", x ascending, paths as CFG_PATH */
};

#define CFG_PATH_MAX 1024
/* A longer line is an error, not two lines: nothing of it is applied. */
#define CFG_LINE_MAX 4096
/* A scenario is a few KiB of text; a larger file is refused rather than
 * read (a wrong argument must not fill memory). */
#define CFG_FILE_MAX (1024 * 1024)
#define CFG_LIST_MAX 16

struct cfg_double_list {
    int count;
    double v[CFG_LIST_MAX];
};

struct cfg_int_list {
    int count;
    int v[CFG_LIST_MAX];
};

#define CFG_KEYED_MAX 8

/* A list of paths, each under a number (e.g. a delay in ms), ascending. */
struct cfg_keyed_paths {
    int count;
    double key[CFG_KEYED_MAX];
    char path[CFG_KEYED_MAX][CFG_PATH_MAX];
};

struct cfg_key {
    const char *section;
    const char *name;
    enum cfg_type type;
    size_t offset;              /* into the configured struct */
    double def, min, max;       /* numbers; for lists, bounds of each element (keyed paths: of each key) */
    const char *unit;
    const char *def_str;        /* default of enums (a name), paths, strings and lists */
    const char *const *names;   /* enum names, NULL-terminated */
    const char *help;
};

/* Where each key got its value: "default", a file and line, or "--set". */
struct cfg_origin {
    char where[CFG_PATH_MAX + 32];
};

struct cfg_table {
    const struct cfg_key *keys;
    size_t count;
};

/* Fills every key with its default. */
int cfg_set_defaults(const struct cfg_table *t, void *base, struct cfg_origin *origins,
                     struct ives_err *err);

/* Parses an INI file into base. Unknown sections or keys, malformed lines,
 * keys set twice and values of the wrong type or out of range are errors. */
int cfg_parse_file(const struct cfg_table *t, void *base, struct cfg_origin *origins,
                   const char *path, struct ives_err *err);

/* The same from text in memory (len bytes, NUL bytes refused): name is the
 * file's name in messages, dir the folder relative paths resolve against
 * (NULL or "": as given). */
int cfg_parse_text(const struct cfg_table *t, void *base, struct cfg_origin *origins, const char *name,
                   const char *dir, const char *text, size_t len, struct ives_err *err);

/* Applies one "section.key=value" override. */
int cfg_parse_override(const struct cfg_table *t, void *base, struct cfg_origin *origins,
                       const char *assignment, struct ives_err *err);

/* "file:line: key 'section.name'" or "--set section.name" for messages. */
const char *cfg_where(const struct cfg_table *t, const struct cfg_origin *origins,
                      const char *section, const char *name);

/* Writes the effective configuration as INI, with units and origins as comments. */
void cfg_dump(const struct cfg_table *t, const void *base, const struct cfg_origin *origins,
              FILE *out);

#endif
