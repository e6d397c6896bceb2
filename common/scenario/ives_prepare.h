/*
 * ives_prepare: what every process that runs a scenario derives from it
 * before it starts anything, and so every check it makes of the scenario's
 * content there. One path, so that no two processes judge a scenario
 * differently: each lab service runs it before it joins DDS
 * (ives_service_main), ives-sim before its runs, and ives-sim
 * --print-scenario, which deploy/ives-lab runs before it starts a process.
 */
#ifndef IVES_PREPARE_H
#define IVES_PREPARE_H

#include <stdint.h>

#include "ives_err.h"
#include "ives_params.h"
#include "ives_scenario.h"

/* The runs s asks for (ives_scenario_runs, into runs[IVES_MAX_RUNS]), its
 * hash (ives_scenario_hash, which reads every file it names), and the gains
 * of every case, with the schedule's designs (ives_gains_load_cases, into
 * gains[IVES_NCASES]). The gains are checked even for a caller that drives
 * no controller, so that a bad gains file stops every service at its start
 * rather than the controller alone once the others have joined the lab.
 * hash and gains may be NULL. Returns the number of runs, or -1 (err). */
int ives_scenario_prepare(const struct ives_scenario *s, struct ives_run_spec *runs, uint64_t *hash,
                          struct controller_gains *gains, struct ives_err *err);

#endif
