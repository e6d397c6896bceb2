/*
 * sim_runs: ives-sim --print-runs: every run of a scenario, in the lab's
 * run_index order (ives_scenario_runs), with what a process that joins the
 * lab needs to know of it (docs/protocol.md): its case, structure, gains,
 * delay and UEMF, its duration, and for each data topic its publisher's
 * period and its samples (stamped 0, P, ..., the last stamp: T/P + 1 of
 * them); and the scenario hash every sample and status carries.
 * Units: ms for periods and delays, s for durations, ns for stamps.
 */
#ifndef SIM_RUNS_H
#define SIM_RUNS_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "ives_err.h"
#include "ives_params.h"
#include "ives_scenario.h"

enum sim_runs_format { SIM_RUNS_TABLE, SIM_RUNS_JSON };

/* Prints the n runs of specs (gains: each case's, as loaded) to out. 0, or
 * -1 (err) when the JSON cannot be built. */
int sim_print_runs(FILE *out, const struct ives_scenario *s, const struct ives_run_spec *specs, int n,
                   const struct controller_gains *gains, uint64_t hash, enum sim_runs_format format,
                   struct ives_err *err);

#endif
