/*
 * ives_prepare: the one check of a scenario before anything starts
 * (ives_prepare.h).
 */
#include "ives_prepare.h"

#include <stdlib.h>

#include "ives_gains.h"

int ives_scenario_prepare(const struct ives_scenario *s, struct ives_run_spec *runs, uint64_t *hash,
                          struct controller_gains *gains, struct ives_err *err)
{
    uint64_t h = 0;
    int n = ives_scenario_runs(s, runs, IVES_MAX_RUNS, err);
    if (n < 0 || ives_scenario_hash(s, &h, err) < 0)
        return -1;
    /* a few kB per case: off the stack of a caller that only checks them */
    struct controller_gains *g = gains ? gains : malloc(sizeof *g * IVES_NCASES);
    if (!g)
        return ives_err_set(err, "scenario: out of memory");
    int rc = ives_gains_load_cases(s, g, err);
    if (g != gains)
        free(g);
    if (rc < 0)
        return -1;
    if (hash)
        *hash = h;
    return n;
}
