/*
 * ives_lab_table: the one table of who talks to whom (docs/topics.md,
 * docs/architecture.md): each service's name, the topics it reads and
 * writes, and the scenario key of its period; the physics links; the
 * permissions each service needs (--print-topics). Everything else in the
 * lab asks this table.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "ives_lab.h"
#include "ives_lab_node.h"
#include "ives_lab_topics.h"
#include "ives_scenario.h"

_Static_assert((int)IVES_NTOPICS == (int)IVES_NLINKS && (int)IVES_T_PLANT_STATE == (int)IVES_LINK_PLANT_STATE &&
                   (int)IVES_T_ROAD_WINDOW == (int)IVES_LINK_ROAD_WINDOW &&
                   (int)IVES_T_SRM_BLOCK == (int)IVES_LINK_SRM_BLOCK &&
                   (int)IVES_T_TIRE_BLOCK == (int)IVES_LINK_TIRE_BLOCK && (int)IVES_T_CONTROL == (int)IVES_LINK_CONTROL,
               "the scenario's latency links are the lab's topics, in its order");

/* Who reads and writes what, and at which rate: the one place
 * (docs/topics.md, docs/architecture.md). */
#define PERIOD(f) offsetof(struct ives_scenario, f)
#define ONE_BASE_STEP SIZE_MAX
static const struct {
    const char *name;
    unsigned reads;        /* bit per enum ives_topic */
    unsigned writes;
    const char *period_key; /* the scenario key of its period, in base steps */
    size_t period_offset;   /* that int in struct ives_scenario; ONE_BASE_STEP: the plant */
    bool copies;            /* reads the copies of its inputs, in batches (idl/ives.idl) */
} lab_services[IVES_NSERVICES] = {
    [IVES_S_ROAD] = {"road", BIT(IVES_T_PLANT_STATE), BIT(IVES_T_ROAD_WINDOW), "road.period_steps",
                     PERIOD(road_period_steps)},
    [IVES_S_SRM] = {"srm", BIT(IVES_T_PLANT_STATE), BIT(IVES_T_SRM_BLOCK), "srm.period_steps",
                    PERIOD(srm_period_steps)},
    [IVES_S_TIRE] = {"tire", BIT(IVES_T_PLANT_STATE) | BIT(IVES_T_ROAD_WINDOW), BIT(IVES_T_TIRE_BLOCK),
                     "tire.period_steps", PERIOD(tire_period_steps)},
    [IVES_S_CONTROLLER] = {"controller", BIT(IVES_T_PLANT_STATE), BIT(IVES_T_CONTROL),
                           "controller.period_steps", PERIOD(controller.period_steps)},
    [IVES_S_PLANT] = {"plant", BIT(IVES_T_SRM_BLOCK) | BIT(IVES_T_TIRE_BLOCK) | BIT(IVES_T_CONTROL),
                      BIT(IVES_T_PLANT_STATE), "run.exchange_us", ONE_BASE_STEP},
    /* the witness, off the critical path: it reads each topic's copy,
     * gathered in batches by the topic's own publisher */
    [IVES_S_RECORDER] = {"recorder", ALL_TOPICS, 0, NULL, 0, true},
};

int ives_service_period_steps(const struct ives_scenario *s, enum ives_service svc)
{
    if (!lab_services[svc].period_key)
        return 0;
    if (lab_services[svc].period_offset == ONE_BASE_STEP)
        return 1;
    int steps;
    memcpy(&steps, (const char *)s + lab_services[svc].period_offset, sizeof steps);
    return steps;
}

const char *ives_service_period_key(enum ives_service svc)
{
    return lab_services[svc].period_key;
}

const char *ives_topic_name(enum ives_topic t)
{
    return t < IVES_NTOPICS ? ives_topic_table[t].name : "?";
}

size_t ives_topic_mem_size(enum ives_topic t)
{
    return t < IVES_NTOPICS ? ives_topic_table[t].mem_size : 0;
}

const char *ives_service_name(enum ives_service s)
{
    return s < IVES_NSERVICES ? lab_services[s].name : "?";
}

const char *lab_service_name(enum ives_service s)
{
    return ives_service_name(s);
}

enum ives_service ives_topic_publisher(enum ives_topic t)
{
    return ives_topic_table[t].publisher;
}

bool ives_service_reads(enum ives_service s, enum ives_topic t)
{
    return (lab_services[s].reads & BIT(t)) != 0;
}

bool ives_service_writes(enum ives_service s, enum ives_topic t)
{
    return (lab_services[s].writes & BIT(t)) != 0;
}

bool ives_link_is_physics(enum ives_topic t, enum ives_service consumer)
{
    /* Not the control loop (state to controller, command to plant), where
     * latency belongs; nor the plant's position to the road, which only
     * places the road's window, and whose staleness shows downstream (a
     * window that does not reach the tyre's block: the tyre holds its last
     * block, which goes stale at the plant); nor the recorder, which only
     * watches. */
    switch (t) {
    case IVES_T_ROAD_WINDOW:
        return consumer == IVES_S_TIRE;
    case IVES_T_PLANT_STATE:
        return consumer == IVES_S_SRM || consumer == IVES_S_TIRE;
    case IVES_T_SRM_BLOCK:
    case IVES_T_TIRE_BLOCK:
        return consumer == IVES_S_PLANT;
    default:
        return false;
    }
}

/* The topics every service has besides the service table's: its status,
 * and in real time the run statistics, written by every periodic service
 * and read by the recorder (lab_create_endpoints). */
const char lab_status_topic[] = "ives_status";
const char lab_stats_topic[] = "ives_run_stats";

bool lab_writes_stats(enum ives_service s)
{
    return s != IVES_S_RECORDER;
}

bool lab_reads_copies(enum ives_service s)
{
    return lab_services[s].copies;
}

bool lab_reads_copy(unsigned external, enum ives_service s, enum ives_topic t)
{
    return lab_services[s].copies && !(external & BIT(ives_topic_table[t].publisher));
}

const char *lab_input_topic_name(unsigned external, enum ives_service s, enum ives_topic t)
{
    return lab_reads_copy(external, s, t) ? ives_topic_table[t].copy_name : ives_topic_table[t].name;
}

void ives_lab_print_topics(FILE *out, enum ives_service s)
{
    for (int t = 0; t < IVES_NTOPICS; t++) {
        if (ives_service_writes(s, (enum ives_topic)t))
            fprintf(out, "publish %s\n", ives_topic_table[t].name);
        /* both the copy and the topic: whether a publisher is the lab's own
         * or external (--external) is the launcher's choice, after the PKI */
        if (ives_service_writes(s, (enum ives_topic)t) && lab_copy_readers_of(0, (enum ives_topic)t) > 0)
            fprintf(out, "publish %s\n", ives_topic_table[t].copy_name);
        if (ives_service_reads(s, (enum ives_topic)t) && lab_services[s].copies)
            fprintf(out, "subscribe %s\n", ives_topic_table[t].copy_name);
        if (ives_service_reads(s, (enum ives_topic)t))
            fprintf(out, "subscribe %s\n", ives_topic_table[t].name);
    }
    fprintf(out, "publish %s\nsubscribe %s\n", lab_status_topic, lab_status_topic);
    fprintf(out, "%s %s\n", lab_writes_stats(s) ? "publish" : "subscribe", lab_stats_topic);
    /* the clock check (ives_rt_clock.c): the others ask, the plant answers */
    fprintf(out, "%s %s\n%s %s\n", s == IVES_S_PLANT ? "subscribe" : "publish", lab_clock_topic,
            s == IVES_S_PLANT ? "publish" : "subscribe", lab_clock_answer_topic);
}

int lab_readers_of(unsigned external, enum ives_topic t)
{
    int n = 0;
    for (int s = 0; s < IVES_NSERVICES; s++)
        n += ives_service_reads((enum ives_service)s, t) && !lab_reads_copy(external, (enum ives_service)s, t);
    return n;
}

int lab_copy_readers_of(unsigned external, enum ives_topic t)
{
    int n = 0;
    for (int s = 0; s < IVES_NSERVICES; s++)
        n += ives_service_reads((enum ives_service)s, t) && lab_reads_copy(external, (enum ives_service)s, t);
    return n;
}
