/*
 * ives_inproc: the in-process transport (ives_transport.h) and the
 * deployment that uses it: every component of one run in the calling
 * thread, no DDS, no other thread. The samples go through plain slots, two
 * per topic (the one visible now and the next), and each component sees the
 * sample the exchange rule names (ives_exchange_rule.h), as over DDS in
 * lockstep. ives-sim, ives-synth's simulated checks and the benchmark run
 * through it (services/sim/sim_runner.c), so that the single-process
 * reference and the lab are the same components on two transports.
 * Simulation time only, whatever run.mode says; times are integer ns.
 */
#ifndef IVES_INPROC_H
#define IVES_INPROC_H

#include <stdio.h>

#include "ives_service.h"

/* What the deployment is handed of the run as it goes: every plant state,
 * with the records of the step that ended at its stamp (what the recorder
 * takes over DDS). */
struct ives_inproc_sink {
    void *user;
    ives_return_t (*plant_state)(void *user, const struct ives_plant_msg *m, struct ives_err *err);
};

/* Where the run's time went, per service (the benchmark's figures). */
struct ives_inproc_stats {
    double step_wall_s[IVES_NSERVICES];   /* wall time in each component's hooks, s */
    long internal_steps[IVES_NSERVICES];  /* the models' own steps (the plant: CVODE's) */
};

/*
 * Runs spec with the n periodic components comps (no recorder; each at most
 * once) over the in-process transport: init, run_begin, the prologues (the
 * plant's state stamped 0 first, then the others in the service table's
 * order, so the road's first window is there before the tyre reads it), at
 * every base step t_k the plant's step and then each other component whose
 * boundary t_k is, the epilogues, run_end and finish. The plant steps first
 * because its state at t_k is the one sample stamped at a boundary that the
 * others read there. given as ives_component_given says (NULL: each builds
 * its own); log takes the components' messages; stats may be NULL. Returns
 * IVES_RC_OK or IVES_RC_ERROR (err).
 */
ives_return_t ives_inproc_run(const struct ives_component *const *comps, int n, const struct ives_scenario *s,
                              const struct ives_run_spec *spec, const struct ives_component_given *given,
                              const struct ives_inproc_sink *sink, FILE *log, struct ives_inproc_stats *stats,
                              struct ives_err *err);

/*
 * What the components make of the scenario as spec's run begins, made and
 * undone without a step: init, run_begin, run_end and finish, in the mode
 * the scenario names (in real time the controller counts no delay of its
 * own: the lab injects it on the link). Their models' own parameter checks
 * (a chopping band wider than the current limit, a tyre singular at the set
 * speed) run only there: deploy/ives-lab runs this (ives-sim
 * --print-scenario) before it starts a process. IVES_RC_OK or
 * IVES_RC_ERROR (err).
 */
ives_return_t ives_inproc_check(const struct ives_component *const *comps, int n, const struct ives_scenario *s,
                                const struct ives_run_spec *spec, const struct ives_component_given *given,
                                FILE *log, struct ives_err *err);

#endif
