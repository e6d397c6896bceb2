/*
 * ives_transport: what carries a component's samples, behind one small
 * table of functions (as redis' ae.c keeps its event backends), so that a
 * component's steps do not know whether their peers share its thread or sit
 * across the network (docs/architecture.md, "Components, transports,
 * deployments"). Three transports:
 *   in-process  ives_inproc.c: plain slots, no DDS; every
 *               component of a run in one thread, stepped by
 *               ives_inproc_run in simulation time. ives-sim is this.
 *   lockstep    ives_transport_dds.c: DDS; each input waited for at its exact
 *               stamp (the handshake, pinning, sequence accounting).
 *   realtime    ives_transport_dds.c: DDS; the wall clock (the start barrier,
 *               pacing, the newest input, injection, liveliness).
 * Every transport takes the exchange rule from ives_exchange_rule.h (which
 * stamp is visible at a step) but the real-time one, which hands over the
 * newest sample. Times are integer ns of simulation time.
 */
#ifndef IVES_TRANSPORT_H
#define IVES_TRANSPORT_H

#include <stdbool.h>
#include <stdint.h>

#include "ives_err.h"
#include "ives_lab.h"

struct ives_service_ctx;
struct ives_component;

struct ives_transport {
    const char *name;
    /* the sample of topic t that the step at t_ns sees (real time: the
     * newest; IVES_RC_NONE when there is none), valid until the next get of t */
    ives_return_t (*get)(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, int64_t t_ns,
                         const void **sample, struct ives_lab_meta *meta, struct ives_err *err);
    /* publishes sample, stamped by its own t_ns (meta NULL: produced now) */
    ives_return_t (*put)(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, const void *sample,
                         const struct ives_lab_meta *meta, struct ives_err *err);
    /* real time only (NULL elsewhere): what get would hand over now */
    ives_return_t (*peek)(struct ives_service_ctx *c, enum ives_topic t, uint32_t run, int64_t t_now_ns,
                          struct ives_lab_meta *meta, int64_t *stamp_ns, bool *stale, struct ives_err *err);
    /* DDS: before the component's DDS entities are made (real time: its
     * thread's scheduling, into c->sched); may be NULL */
    void (*prepare)(struct ives_service_ctx *c);
    /* DDS: after the handshake, before the first run (real time: the
     * receive thread); may be NULL */
    ives_return_t (*start)(struct ives_service_ctx *c, struct ives_err *err);
    /* The DDS transports run one component per thread: these drive its run
     * (before run_begin; the boundaries after the prologue; after the
     * epilogue). The in-process transport has none: ives_inproc_run steps
     * every component of the run itself. */
    ives_return_t (*run_begin)(struct ives_service_ctx *c, uint32_t run, struct ives_err *err);
    ives_return_t (*steps)(struct ives_service_ctx *c, const struct ives_component *comp, uint32_t run,
                           struct ives_err *err);
    ives_return_t (*run_end)(struct ives_service_ctx *c, uint32_t run, struct ives_err *err);
};

extern const struct ives_transport ives_transport_lockstep;
extern const struct ives_transport ives_transport_realtime;
extern const struct ives_transport ives_transport_inproc;

#endif
