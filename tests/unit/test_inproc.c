/*
 * test_inproc: the in-process transport and its one-thread deployment
 * (common/lab/ives_inproc.c), with toy components that check the exchange
 * rule at every step instead of computing physics:
 *   - every component reads the plant state stamped exactly at its boundary;
 *   - the plant at t reads the SRM and tyre blocks stamped with the latest
 *     stamp <= t on their publishers' grids, and the tyre the road window
 *     likewise, although the next sample (stamped t + P) is already out
 *     (the stamps worked out in the test from the toy's periods, three of
 *     them by hand);
 *   - the sink gets every plant state once, in order, the last stamped at
 *     the run's end;
 *   - a component that asks for a sample not yet published (out of the
 *     exchange's order) fails the run with the topic and stamp named, and
 *     every component's run_end and finish are called all the same.
 * Units: ns.
 */
#include <stdio.h>
#include <string.h>

#include "ives_inproc.h"
#include "ives_test.h"

/* What the toys saw: the test's record, not the project's state. */
static struct toy_log {
    int wrong;             /* reads that did not get the stamp the rule names */
    int spot;              /* of the three reads checked by hand, those right */
    int reads;
    int states;            /* plant states the sink got */
    int64_t last_state;    /* the stamp of the last one */
    int out_of_order;      /* states the sink got not in order */
    int finished, ended;   /* finish and run_end calls */
    bool future;           /* the srm toy asks for the plant's next state */
} toy;

/* The toy scenario's periods in base steps (toy_scenario), by topic. */
static const int toy_period_steps[IVES_NTOPICS] = {
    [IVES_T_PLANT_STATE] = 1, [IVES_T_ROAD_WINDOW] = 10, [IVES_T_SRM_BLOCK] = 2, [IVES_T_TIRE_BLOCK] = 5,
    [IVES_T_CONTROL] = 1};

/* The stamp the exchange rule names, worked out here from the toy's own
 * periods and not by the code under test: the last boundary of the
 * publisher's grid at or before `at`. */
static int64_t toy_visible(const struct ives_service_ctx *c, enum ives_topic t, int64_t at)
{
    const int64_t p = toy_period_steps[t] * c->x.h_ns;
    return at - at % p;
}

static void toy_expect(struct ives_service_ctx *c, enum ives_topic t, int64_t at, const void *sample)
{
    const int64_t want = toy_visible(c, t, at);
    int64_t got = -1;
    switch (t) {
    case IVES_T_PLANT_STATE: got = ((const struct ives_plant_msg *)sample)->st.t_ns; break;
    case IVES_T_ROAD_WINDOW: got = ((const struct ives_road_window *)sample)->t_ns; break;
    case IVES_T_SRM_BLOCK: got = ((const struct ives_srm_block *)sample)->t_ns; break;
    case IVES_T_TIRE_BLOCK: got = ((const struct ives_tire_block *)sample)->t_ns; break;
    default: break;
    }
    toy.reads++;
    /* three reads by hand, at h = 1 ms: the tyre at 5 ms sees the road's
     * window stamped 0; the plant at 9 ms the tyre's block stamped 5 ms and
     * the srm's stamped 8 ms */
    const int64_t ms = c->x.h_ns;
    if (c->self == IVES_S_TIRE && t == IVES_T_ROAD_WINDOW && at == 5 * ms)
        toy.spot += got == 0;
    if (c->self == IVES_S_PLANT && t == IVES_T_TIRE_BLOCK && at == 9 * ms)
        toy.spot += got == 5 * ms;
    if (c->self == IVES_S_PLANT && t == IVES_T_SRM_BLOCK && at == 9 * ms)
        toy.spot += got == 8 * ms;
    if (got != want) {
        toy.wrong++;
        fprintf(stderr, "  %s at %lld ns read %s stamped %lld, not %lld\n", ives_service_name(c->self),
                (long long)at, ives_topic_name(t), (long long)got, (long long)want);
    }
}

static ives_return_t toy_read(struct ives_service_ctx *c, enum ives_topic t, int64_t at, struct ives_err *err)
{
    const void *sample;
    ives_return_t rc = ives_service_input(c, t, 0, at, &sample, NULL, err);
    if (rc == IVES_RC_OK)
        toy_expect(c, t, at, sample);
    return rc;
}

/* The toy plant: its state at t, then its inputs visible at t. */
struct toy_plant { struct ives_plant_msg msg; };

static ives_return_t toy_plant_publish(struct ives_service_ctx *c, int64_t t, struct ives_err *err)
{
    struct toy_plant *p = c->user;
    p->msg.st.t_ns = t;
    p->msg.n_rec = 0;
    return ives_service_output(c, IVES_T_PLANT_STATE, 0, &p->msg, NULL, err);
}

static ives_return_t toy_plant_prologue(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    (void)run;
    return toy_plant_publish(c, 0, err);
}

static ives_return_t toy_plant_step(struct ives_service_ctx *c, uint32_t run, int64_t t, struct ives_err *err)
{
    (void)run;
    ives_return_t rc = t > 0 ? toy_plant_publish(c, t, err) : IVES_RC_OK;
    if (rc == IVES_RC_OK)
        rc = toy_read(c, IVES_T_SRM_BLOCK, t, err);
    if (rc == IVES_RC_OK)
        rc = toy_read(c, IVES_T_TIRE_BLOCK, t, err);
    return rc;
}

static ives_return_t toy_plant_epilogue(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    (void)run;
    return toy_plant_publish(c, c->x.n_steps * c->x.h_ns, err);
}

static void toy_run_end(struct ives_service_ctx *c, uint32_t run)
{
    (void)c;
    (void)run;
    toy.ended++;
}

static void toy_finish(struct ives_service_ctx *c)
{
    (void)c;
    toy.finished++;
}

static const struct ives_component toy_plant_component = {
    .self = IVES_S_PLANT, .state_size = sizeof(struct toy_plant), .prologue = toy_plant_prologue,
    .step = toy_plant_step, .epilogue = toy_plant_epilogue, .run_end = toy_run_end, .finish = toy_finish};

/* The toy srm: the plant state at t, a block stamped t + P. */
struct toy_srm { struct ives_srm_block blk; };

static ives_return_t toy_srm_prologue(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    struct toy_srm *v = c->user;
    (void)run;
    v->blk.t_ns = 0;
    return ives_service_output(c, IVES_T_SRM_BLOCK, 0, &v->blk, NULL, err);
}

static ives_return_t toy_srm_step(struct ives_service_ctx *c, uint32_t run, int64_t t, struct ives_err *err)
{
    struct toy_srm *v = c->user;
    (void)run;
    ives_return_t rc = toy_read(c, IVES_T_PLANT_STATE, toy.future ? t + c->x.h_ns : t, err);
    if (rc != IVES_RC_OK)
        return rc;
    v->blk.t_ns = t + c->period_ns;
    return ives_service_output(c, IVES_T_SRM_BLOCK, 0, &v->blk, NULL, err);
}

static const struct ives_component toy_srm_component = {
    .self = IVES_S_SRM, .state_size = sizeof(struct toy_srm), .prologue = toy_srm_prologue,
    .step = toy_srm_step, .run_end = toy_run_end, .finish = toy_finish};

/* The toy road: a window stamped t + P from the plant state at t. */
struct toy_road { struct ives_road_window w; };

static ives_return_t toy_road_publish(struct ives_service_ctx *c, int64_t t, int64_t stamp, struct ives_err *err)
{
    struct toy_road *v = c->user;
    ives_return_t rc = toy_read(c, IVES_T_PLANT_STATE, t, err);
    if (rc != IVES_RC_OK)
        return rc;
    v->w.t_ns = stamp;
    v->w.count = 2;
    return ives_service_output(c, IVES_T_ROAD_WINDOW, 0, &v->w, NULL, err);
}

static ives_return_t toy_road_prologue(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    (void)run;
    return toy_road_publish(c, 0, 0, err);
}

static ives_return_t toy_road_step(struct ives_service_ctx *c, uint32_t run, int64_t t, struct ives_err *err)
{
    (void)run;
    return toy_road_publish(c, t, t + c->period_ns, err);
}

static const struct ives_component toy_road_component = {
    .self = IVES_S_ROAD, .state_size = sizeof(struct toy_road), .prologue = toy_road_prologue,
    .step = toy_road_step, .run_end = toy_run_end, .finish = toy_finish};

/* The toy tyre: the plant state and the road window at t, a block stamped t + P. */
struct toy_tire { struct ives_tire_block blk; };

static ives_return_t toy_tire_publish(struct ives_service_ctx *c, int64_t t, int64_t stamp, struct ives_err *err)
{
    struct toy_tire *v = c->user;
    ives_return_t rc = toy_read(c, IVES_T_PLANT_STATE, t, err);
    if (rc == IVES_RC_OK)
        rc = toy_read(c, IVES_T_ROAD_WINDOW, t, err);
    if (rc != IVES_RC_OK)
        return rc;
    v->blk.t_ns = stamp;
    return ives_service_output(c, IVES_T_TIRE_BLOCK, 0, &v->blk, NULL, err);
}

static ives_return_t toy_tire_prologue(struct ives_service_ctx *c, uint32_t run, struct ives_err *err)
{
    (void)run;
    return toy_tire_publish(c, 0, 0, err);
}

static ives_return_t toy_tire_step(struct ives_service_ctx *c, uint32_t run, int64_t t, struct ives_err *err)
{
    (void)run;
    return toy_tire_publish(c, t, t + c->period_ns, err);
}

static const struct ives_component toy_tire_component = {
    .self = IVES_S_TIRE, .state_size = sizeof(struct toy_tire), .prologue = toy_tire_prologue,
    .step = toy_tire_step, .run_end = toy_run_end, .finish = toy_finish};

static ives_return_t toy_sink(void *user, const struct ives_plant_msg *m, struct ives_err *err)
{
    (void)user;
    (void)err;
    if (toy.states > 0 && m->st.t_ns <= toy.last_state)
        toy.out_of_order++;
    toy.states++;
    toy.last_state = m->st.t_ns;
    return IVES_RC_OK;
}

/* A scenario whose periods differ: srm every 2 base steps, tyre every 5,
 * road every 10; 0.1 s. */
static struct ives_scenario toy_scenario(void)
{
    struct ives_scenario s = *ives_test_defaults();
    s.srm_period_steps = 2;
    s.tire_period_steps = 5;
    s.road_period_steps = 10;
    s.run.duration_s = 0.1;
    return s;
}

static ives_return_t toy_run(const struct ives_scenario *s, bool future, struct ives_err *err)
{
    /* not in the stepping order: the deployment sorts them, the plant first */
    const struct ives_component *const comps[] = {&toy_tire_component, &toy_srm_component, &toy_road_component,
                                                  &toy_plant_component};
    const struct ives_run_spec spec = {.case_no = 1, .structure = PLANT_PASSIVE};
    const struct ives_inproc_sink sink = {.user = NULL, .plant_state = toy_sink};
    memset(&toy, 0, sizeof toy);
    toy.future = future;
    return ives_inproc_run(comps, 4, s, &spec, NULL, &sink, stderr, NULL, err);
}

static void test_exchange_order(void)
{
    struct ives_scenario s = toy_scenario();
    struct ives_exchange x;
    ives_exchange_init(&x, &s);
    struct ives_err err = {{0}, 0};
    ives_return_t rc = toy_run(&s, false, &err);
    CHECK(rc == IVES_RC_OK, "the toy run failed: %s", err.msg);
    CHECK(toy.wrong == 0, "%d of %d reads got a stamp the exchange rule does not name", toy.wrong, toy.reads);
    CHECK(toy.spot == 3, "%d of the 3 reads checked by hand were right", toy.spot);
    /* the plant reads 2 every base step, the srm 1 every 2, the road 1 every
     * 10, the tyre 2 every 5; the prologues 1 (road) and 2 (tyre) */
    const long want_reads = 2 * x.n_steps + x.n_steps / 2 + x.n_steps / 10 + 2 * (x.n_steps / 5) + 3;
    CHECK(toy.reads == want_reads, "%d reads, not %ld", toy.reads, want_reads);
    CHECK(toy.states == x.n_steps + 1, "the sink got %d states, not %lld", toy.states, (long long)x.n_steps + 1);
    CHECK(toy.out_of_order == 0, "%d states out of order", toy.out_of_order);
    CHECK(toy.last_state == x.n_steps * x.h_ns, "the last state stamped %lld ns", (long long)toy.last_state);
    CHECK(toy.ended == 4 && toy.finished == 4, "run_end %d, finish %d times", toy.ended, toy.finished);
}

static void test_out_of_order(void)
{
    struct ives_scenario s = toy_scenario();
    struct ives_err err = {{0}, 0};
    ives_return_t rc = toy_run(&s, true, &err);
    CHECK(rc == IVES_RC_ERROR, "a read of the plant's next state passed (%d)", rc);
    CHECK(strstr(err.msg, "the srm asked for the ives_plant_state stamped 0.001000 s") != NULL,
          "the error does not name the topic and stamp: %s", err.msg);
    CHECK(toy.ended == 4 && toy.finished == 4, "after the failure run_end %d, finish %d times", toy.ended,
          toy.finished);
}

int main(void)
{
    test_exchange_order();
    test_out_of_order();
    return ives_test_finish("test_inproc");
}
