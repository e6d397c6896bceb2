/*
 * external_controller: a controller of your own for the IVES lab, on
 * Eclipse Cyclone DDS, written from docs/protocol.md alone (it uses the
 * lab's IDL, idl/ives.idl, and nothing else of the project). It is the
 * template of "bring your own service": start a lab without its controller,
 *
 *   deploy/ives-lab run SCENARIO --external controller --logs LOGS &
 *   ives-sim SCENARIO --print-runs json >runs.json
 *   eval "$(deploy/ives-lab env controller --lab LOGS)"
 *   ives-example-controller runs.json "$IVES_LAB_DOMAIN" "$IVES_LAB_RUN_ID"
 *
 * and the lab's results are those of its own controller, byte for byte
 * (tests/cli/test_lab_external.sh). Lockstep only. The law, from the run
 * list: u = clamp(K x22, +-u_max) on the plant state delay_periods
 * controller periods old (zero before), written stamped t + P for the state
 * stamped t. Units: SI, times in ns.
 */
#include <cjson/cJSON.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "dds/dds.h"
#include "ives.h"

#define NSERVICES 6           /* road, srm, tire, controller, plant, recorder */
#define MAX_DELAY 1000        /* controller periods of delay it can hold */
#define TIMEOUT_NS DDS_SECS(60)

static const char *const service_names[NSERVICES] = {"road", "srm", "tire", "controller", "plant", "recorder"};

/* One run of the run list (ives-sim --print-runs json). */
struct run {
    int controlled;           /* ass_dvas: the controller publishes */
    double k[ives_NSTATE22], u_max_n;
    int delay_periods;
    int64_t period_ns, last_ns; /* ives_control: its period, its last stamp */
};

struct ctl {
    dds_entity_t pp, state_reader, control_writer, status_reader, status_writer;
    dds_entity_t waitset;         /* wakes on a plant state */
    char run_id[ives_RUN_ID_MAX + 1];
    uint64_t hash, control_seq, status_seq;
    int peer_state[NSERVICES]; /* latest ives_ServiceState of each, -1: none yet */
};

static int64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

/* Every call that can fail is checked at once; this names the failed one. */
static int fail(const char *what, dds_return_t rc)
{
    fprintf(stderr, "external_controller: %s: %s\n", what, rc < 0 ? dds_strretcode(rc) : "failed");
    return -1;
}

/* The run list: the scenario hash and each run's law. */
static int load_runs(const char *path, struct ctl *c, struct run **runs, int *n_runs)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return fail(path, 0);
    static char text[1 << 20];
    size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = '\0';
    cJSON *root = cJSON_Parse(text);
    const cJSON *list = cJSON_GetObjectItem(root, "runs");
    const cJSON *hash = cJSON_GetObjectItem(root, "scenario_hash");
    if (!cJSON_IsArray(list) || !cJSON_IsString(hash) || sscanf(hash->valuestring, "%" SCNx64, &c->hash) != 1) {
        cJSON_Delete(root);
        return fail("the run list has no runs or scenario_hash", 0);
    }
    *n_runs = cJSON_GetArraySize(list);
    *runs = calloc((size_t)*n_runs, sizeof **runs);
    for (int i = 0; *runs && i < *n_runs; i++) {
        const cJSON *r = cJSON_GetArrayItem(list, i);
        const cJSON *control = cJSON_GetObjectItem(cJSON_GetObjectItem(r, "topics"), "ives_control");
        struct run *o = &(*runs)[i];
        o->period_ns = (int64_t)cJSON_GetNumberValue(cJSON_GetObjectItem(control, "period_ns"));
        o->last_ns = (int64_t)cJSON_GetNumberValue(cJSON_GetObjectItem(control, "last_stamp_ns"));
        o->controlled = cJSON_GetNumberValue(cJSON_GetObjectItem(control, "samples")) > 0;
        if (!o->controlled)
            continue;
        const cJSON *k = cJSON_GetObjectItem(r, "k");
        for (int j = 0; j < ives_NSTATE22; j++)
            o->k[j] = cJSON_GetNumberValue(cJSON_GetArrayItem(k, j));
        o->u_max_n = cJSON_GetNumberValue(cJSON_GetObjectItem(r, "u_max_n"));
        o->delay_periods = (int)cJSON_GetNumberValue(cJSON_GetObjectItem(r, "delay_periods"));
        if (cJSON_GetArraySize(k) != ives_NSTATE22 || o->delay_periods < 0 || o->delay_periods > MAX_DELAY ||
            cJSON_IsTrue(cJSON_GetObjectItem(r, "gain_schedule"))) {
            cJSON_Delete(root);
            return fail("a run this example cannot control (no 9 gains, a delay beyond 1000 periods, a schedule)", 0);
        }
    }
    cJSON_Delete(root);
    return *runs ? 0 : fail("out of memory", 0);
}

/* The QoS of docs/protocol.md: reliable, liveliness 1 s, XCDR1 only. */
static dds_qos_t *lab_qos(dds_history_kind_t history, int32_t depth, dds_durability_kind_t durability)
{
    dds_qos_t *q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
    dds_qset_history(q, history, depth);
    dds_qset_durability(q, durability);
    dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_SECS(1));
    const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
    dds_qset_data_representation(q, 1, xcdr1);
    return q;
}

static int open_entities(struct ctl *c, dds_domainid_t domain)
{
    c->pp = dds_create_participant(domain, NULL, NULL);
    if (c->pp < 0)
        return fail("dds_create_participant", c->pp);
    dds_qos_t *pq = dds_create_qos();
    dds_qset_partition1(pq, c->run_id); /* the run id is the one partition */
    dds_entity_t pub = dds_create_publisher(c->pp, pq, NULL), sub = dds_create_subscriber(c->pp, pq, NULL);
    dds_delete_qos(pq);
    dds_qos_t *data = lab_qos(DDS_HISTORY_KEEP_ALL, 0, DDS_DURABILITY_VOLATILE);
    dds_qos_t *st_w = lab_qos(DDS_HISTORY_KEEP_LAST, 1, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qos_t *st_r = lab_qos(DDS_HISTORY_KEEP_ALL, 0, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_entity_t state = dds_create_topic(c->pp, &ives_PlantState_desc, "ives_plant_state", data, NULL);
    dds_entity_t control = dds_create_topic(c->pp, &ives_Control_desc, "ives_control", data, NULL);
    dds_entity_t status = dds_create_topic(c->pp, &ives_Status_desc, "ives_status", st_w, NULL);
    c->state_reader = dds_create_reader(sub, state, data, NULL);
    c->control_writer = dds_create_writer(pub, control, data, NULL);
    c->status_writer = dds_create_writer(pub, status, st_w, NULL);
    c->status_reader = dds_create_reader(sub, status, st_r, NULL);
    dds_delete_qos(data);
    dds_delete_qos(st_w);
    dds_delete_qos(st_r);
    const dds_entity_t all[] = {pub, sub, state, control, status, c->state_reader, c->control_writer,
                                c->status_writer, c->status_reader};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
        if (all[i] < 0)
            return fail("creating the readers and writers", all[i]);
    c->waitset = dds_create_waitset(c->pp);
    dds_entity_t cond = dds_create_readcondition(c->state_reader, DDS_ANY_STATE);
    dds_return_t rc = cond < 0 ? cond : dds_waitset_attach(c->waitset, cond, 0);
    if (c->waitset < 0 || rc < 0)
        return fail("the waitset", c->waitset < 0 ? c->waitset : rc);
    return 0;
}

static int put_status(struct ctl *c, ives_ServiceState state, uint32_t run_index, int64_t t_ns)
{
    ives_Status st;
    memset(&st, 0, sizeof st);
    snprintf(st.run_id, sizeof st.run_id, "%s", c->run_id);
    snprintf(st.service, sizeof st.service, "controller");
    st.run_index = run_index;
    st.t_ns = t_ns;
    st.seq = c->status_seq++;     /* 0 READY, 1 DONE */
    st.scenario_hash = c->hash;   /* echoed, not recomputed */
    st.state = state;
    st.pid = (int32_t)getpid();
    st.culprit = -1;
    dds_return_t rc = dds_write(c->status_writer, &st);
    return rc < 0 ? fail("writing the status", rc) : 0;
}

/* Takes every status that arrived; -1 when a peer failed or stopped. */
static int poll_status(struct ctl *c)
{
    void *ptrs[16] = {NULL};
    dds_sample_info_t info[16];
    dds_return_t n;
    while ((n = dds_take(c->status_reader, ptrs, info, 16, 16)) > 0) {
        for (int i = 0; i < n; i++) {
            const ives_Status *st = ptrs[i];
            if (!info[i].valid_data || strcmp(st->run_id, c->run_id) != 0)
                continue;
            for (int s = 0; s < NSERVICES; s++)
                if (strcmp(st->service, service_names[s]) == 0 && s != 3)
                    c->peer_state[s] = (int)st->state;
        }
        dds_return_loan(c->status_reader, ptrs, n);
    }
    if (n < 0)
        return fail("taking statuses", n);
    for (int s = 0; s < NSERVICES; s++)
        if (c->peer_state[s] == ives_SERVICE_FAILED || c->peer_state[s] == ives_SERVICE_STOPPED) {
            fprintf(stderr, "external_controller: stopping: the %s failed or stopped\n", service_names[s]);
            return -1;
        }
    return 0;
}

/* The start handshake of docs/protocol.md. */
static int handshake(struct ctl *c)
{
    for (int64_t until = now_ns() + TIMEOUT_NS; now_ns() < until; dds_sleepfor(DDS_MSECS(10))) {
        dds_publication_matched_status_t sw, cw;
        dds_subscription_matched_status_t pr;
        if (dds_get_publication_matched_status(c->status_writer, &sw) < 0 ||
            dds_get_publication_matched_status(c->control_writer, &cw) < 0 ||
            dds_get_subscription_matched_status(c->state_reader, &pr) < 0 || poll_status(c) < 0)
            return fail("the handshake", 0);
        /* 6 status readers, ours too; the plant and the recorder on
         * ives_control; the plant's writer on ives_plant_state */
        if (c->status_seq == 0 && sw.current_count >= NSERVICES && cw.current_count >= 2 && pr.current_count >= 1 &&
            put_status(c, ives_SERVICE_READY, 0, 0) < 0)
            return -1;
        int ready = c->status_seq > 0;
        for (int s = 0; s < NSERVICES; s++)
            ready = ready && (s == 3 || c->peer_state[s] == ives_SERVICE_READY || c->peer_state[s] == ives_SERVICE_DONE);
        if (ready)
            return 0;
    }
    return fail("the handshake: no READY from every peer within 60 s", 0);
}

/* The plant state of run `run` stamped t: older ones are dropped (the
 * states of runs without control, the last of each run). */
static int take_state(struct ctl *c, uint32_t run, int64_t t, double x[ives_NSTATE22], int64_t *wall_ns)
{
    for (int64_t until = now_ns() + TIMEOUT_NS; now_ns() < until;) {
        void *ptrs[1] = {NULL};
        dds_sample_info_t info;
        dds_return_t n = dds_take(c->state_reader, ptrs, &info, 1, 1);
        if (n < 0)
            return fail("taking ives_plant_state", n);
        if (n == 0) {
            if (poll_status(c) < 0)
                return -1;
            dds_return_t w = dds_waitset_wait(c->waitset, NULL, 0, DDS_MSECS(50));
            if (w < 0)
                return fail("dds_waitset_wait", w);
            continue;
        }
        const ives_PlantState *ps = ptrs[0];
        int found = info.valid_data && strcmp(ps->run_id, c->run_id) == 0 && ps->run_index == run && ps->t_ns == t;
        int beyond = info.valid_data && (ps->run_index > run || (ps->run_index == run && ps->t_ns > t));
        if (found) {
            memcpy(x, ps->x22, sizeof ps->x22);
            *wall_ns = ps->wall_ns;
        }
        int wrong_hash = info.valid_data && ps->scenario_hash != c->hash;
        dds_return_loan(c->state_reader, ptrs, n);
        if (wrong_hash)
            return fail("a plant state of another scenario", 0);
        if (beyond)
            return fail("a plant state was lost (a later one came)", 0);
        if (found) {
            for (int i = 0; i < ives_NSTATE22; i++)
                if (!(x[i] - x[i] == 0.0)) /* NaN or Inf */
                    return fail("a plant state that is not finite", 0);
            return 0;
        }
    }
    return fail("no plant state within 60 s", 0);
}

static int put_control(struct ctl *c, uint32_t run, int64_t t_ns, double u, double u_raw, int64_t state_wall_ns,
                       int64_t state_t_ns)
{
    ives_Control m;
    memset(&m, 0, sizeof m);
    snprintf(m.run_id, sizeof m.run_id, "%s", c->run_id);
    m.run_index = run;
    m.t_ns = t_ns;
    m.seq = c->control_seq++;
    m.scenario_hash = c->hash;
    m.wall_ns = now_ns();
    m.u_n = u;
    m.u_raw_n = u_raw;
    m.tau_sched_ms = -1.0;       /* a fixed gain */
    m.state_wall_ns = state_wall_ns;
    m.state_t_ns = state_t_ns;
    dds_return_t rc = dds_write(c->control_writer, &m);
    return rc < 0 ? fail("writing ives_control", rc) : 0;
}

/* One ass_dvas run: the sample stamped 0, then u(t + P) from x(t - tau). */
static int control_run(struct ctl *c, uint32_t run, const struct run *r)
{
    static double delayed[MAX_DELAY + 1][ives_NSTATE22];
    memset(delayed, 0, sizeof delayed); /* a zero state before the first delay_periods */
    if (put_control(c, run, 0, 0.0, 0.0, -1, -1) < 0)
        return -1;
    for (int64_t t = 0, k = 0; t + r->period_ns <= r->last_ns; t += r->period_ns, k++) {
        double x[ives_NSTATE22];
        int64_t wall;
        if (take_state(c, run, t, x, &wall) < 0)
            return -1;
        memcpy(delayed[k % (r->delay_periods + 1)], x, sizeof x);
        const double *xd = delayed[(k + 1) % (r->delay_periods + 1)];
        if (r->delay_periods == 0)
            xd = x;
        double u_raw = 0.0;
        for (int i = 0; i < ives_NSTATE22; i++)
            u_raw += r->k[i] * xd[i];
        double u = u_raw > r->u_max_n ? r->u_max_n : u_raw < -r->u_max_n ? -r->u_max_n : u_raw;
        if (put_control(c, run, t + r->period_ns, u, u_raw, wall, t) < 0)
            return -1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: %s RUNS.json DOMAIN RUN_ID\n", argv[0]);
        return 2;
    }
    struct ctl c;
    memset(&c, 0, sizeof c);
    for (int s = 0; s < NSERVICES; s++)
        c.peer_state[s] = -1;
    snprintf(c.run_id, sizeof c.run_id, "%s", argv[3]);
    struct run *runs = NULL;
    int n_runs = 0, rc = 1;
    if (load_runs(argv[1], &c, &runs, &n_runs) < 0)
        goto out_free_runs;
    if (open_entities(&c, (dds_domainid_t)atoi(argv[2])) < 0 || handshake(&c) < 0)
        goto out_delete_participant;
    for (int i = 0; i < n_runs; i++)
        if (runs[i].controlled && control_run(&c, (uint32_t)i, &runs[i]) < 0)
            goto out_delete_participant;
    if (put_status(&c, ives_SERVICE_DONE, (uint32_t)(n_runs - 1), 0) < 0)
        goto out_delete_participant;
    /* the end: every command acknowledged, then the plant's and the
     * recorder's DONE (the recorder has then received everything) */
    (void)dds_wait_for_acks(c.control_writer, TIMEOUT_NS);
    for (int64_t until = now_ns() + TIMEOUT_NS; now_ns() < until; dds_sleepfor(DDS_MSECS(10))) {
        if (poll_status(&c) < 0)
            goto out_delete_participant;
        if (c.peer_state[4] == ives_SERVICE_DONE && c.peer_state[5] == ives_SERVICE_DONE) {
            rc = 0;
            break;
        }
    }
    fprintf(stderr, "external_controller: %s\n", rc == 0 ? "done" : "the plant and the recorder did not end");
out_delete_participant:
    if (c.pp > 0)
        dds_delete(c.pp); /* one delete frees every entity */
out_free_runs:
    free(runs);
    return rc;
}
