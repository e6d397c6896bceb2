/*
 * ives_args: the shared command-line parser (ives_args.h).
 */
#include "ives_args.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

int ives_args_value(int argc, char **argv, int *i, const char **value, struct ives_err *err)
{
    if (*i + 1 >= argc)
        return ives_err_set(err, "%s needs a value", argv[*i]);
    *value = argv[++*i];
    return 0;
}

int ives_args_int(int argc, char **argv, int *i, long lo, long hi, long *value, struct ives_err *err)
{
    const char *opt = argv[*i], *text = NULL;
    if (ives_args_value(argc, argv, i, &text, err) < 0)
        return -1;
    char *end = NULL;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (end == text || *end != '\0' || errno == ERANGE || v < lo || v > hi)
        return ives_err_set(err, "%s %s: expected an integer from %ld to %ld", opt, text, lo, hi);
    *value = v;
    return 0;
}

enum ives_args_status ives_args_parse(struct ives_args *a, int argc, char **argv,
                                      bool scenario_required, ives_args_opt_fn own, void *user,
                                      struct ives_err *err)
{
    memset(a, 0, sizeof *a);
    /* at most one --set per two arguments: no fixed limit */
    a->sets = malloc(sizeof *a->sets * (size_t)(argc > 0 ? argc : 1));
    if (!a->sets) {
        ives_err_set(err, "out of memory");
        return IVES_ARGS_BAD;
    }
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        int taken;
        if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
            ives_args_free(a);
            return IVES_ARGS_HELP;
        } else if (strcmp(arg, "--set") == 0) {
            if (ives_args_value(argc, argv, &i, &a->sets[a->n_sets], err) < 0)
                goto out_bad;
            a->n_sets++;
        } else if (own && (taken = own(user, argc, argv, &i, err)) != 0) {
            if (taken < 0)
                goto out_bad;
        } else if (arg[0] == '-' && arg[1] != '\0') {
            ives_err_set(err, "unknown option %s", arg);
            goto out_bad;
        } else if (!a->scenario) {
            a->scenario = arg;
        } else {
            ives_err_set(err, "more than one scenario file (%s, %s)", a->scenario, arg);
            goto out_bad;
        }
    }
    if (scenario_required && !a->scenario) {
        ives_err_set(err, "missing SCENARIO.ini");
        goto out_bad;
    }
    return IVES_ARGS_OK;

out_bad:
    ives_args_free(a);
    return IVES_ARGS_BAD;
}

void ives_args_free(struct ives_args *a)
{
    free(a->sets);
    a->sets = NULL;
    a->n_sets = 0;
}

int ives_args_main(struct ives_args *a, int argc, char **argv, const char *prog,
                   bool scenario_required, ives_args_opt_fn own, void *user, void (*usage)(FILE *))
{
    struct ives_err err;
    switch (ives_args_parse(a, argc, argv, scenario_required, own, user, &err)) {
    case IVES_ARGS_HELP:
        usage(stdout);
        return 0;
    case IVES_ARGS_BAD:
        fprintf(stderr, "%s: %s\n", prog, err.msg);
        usage(stderr);
        return 2;
    case IVES_ARGS_OK:
        break;
    }
    return -1;
}

int ives_args_load_scenario(struct ives_args *a, struct ives_scenario *s, struct ives_err *err)
{
    int rc = ives_scenario_load(s, a->scenario, a->sets, a->n_sets, err);
    ives_args_free(a);
    return rc;
}
