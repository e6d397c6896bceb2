/*
 * ives_args: the one command-line parser of every executable that takes a
 * scenario: `PROG [SCENARIO.ini] [--set section.key=value ...] [own options]`.
 * --set may be given any number of times (they apply in order); -h/--help
 * asks for the usage; every other option goes to the caller's hook.
 */
#ifndef IVES_ARGS_H
#define IVES_ARGS_H

#include <stdbool.h>
#include <stdio.h>

#include "ives_err.h"
#include "ives_scenario.h"

struct ives_args {
    const char *scenario;    /* the scenario file, NULL when none was given */
    const char **sets;       /* the --set assignments, in order */
    int n_sets;
};

/* An executable's own option at argv[*i]: returns 1 when it took it
 * (advancing *i past its value), 0 when the option is not its own, -1 when
 * its value is bad (err says why). */
typedef int (*ives_args_opt_fn)(void *user, int argc, char **argv, int *i, struct ives_err *err);

enum ives_args_status {
    IVES_ARGS_OK = 0,
    IVES_ARGS_HELP = 1,      /* -h or --help: print the usage, exit 0 */
    IVES_ARGS_BAD = -1,      /* err says why: print it and the usage, exit 2 */
};

/* Parses argv[1..argc). With scenario_required, a missing scenario is BAD.
 * own may be NULL. a->sets is allocated (ives_args_free) on OK only. */
enum ives_args_status ives_args_parse(struct ives_args *a, int argc, char **argv,
                                      bool scenario_required, ives_args_opt_fn own, void *user,
                                      struct ives_err *err);
void ives_args_free(struct ives_args *a);

/* For hooks: the value of option argv[*i] (advancing *i), or -1 with
 * "OPT needs a value". */
int ives_args_value(int argc, char **argv, int *i, const char **value, struct ives_err *err);

/* For hooks: argv[*i]'s value as an integer in [lo, hi], or -1 naming it. */
int ives_args_int(int argc, char **argv, int *i, long lo, long hi, long *value, struct ives_err *err);

/* ives_args_parse as every executable's main() handles it: -h/--help prints
 * usage(stdout) and gives 0; a bad command line prints "PROG: reason" and
 * usage(stderr) and gives 2; a good one gives -1: go on. */
int ives_args_main(struct ives_args *a, int argc, char **argv, const char *prog,
                   bool scenario_required, ives_args_opt_fn own, void *user, void (*usage)(FILE *));

/* The scenario of a (the defaults when a->scenario is NULL) with its --set
 * overrides (ives_scenario_load's contract). Frees a->sets, whatever the
 * outcome; a->scenario (a pointer into argv) stays valid. */
int ives_args_load_scenario(struct ives_args *a, struct ives_scenario *s, struct ives_err *err);

#endif
