/*
 * ives-container: several components of the lab in one process, one thread
 * each (docs/architecture.md, "Components and deployments"), as a ROS 2
 * component container holds nodes.
 *
 *   ives-container --components srm,tire,plant [--logs DIR] SCENARIO.ini
 *                  [--set section.key=value ...] [--domain N] [--run-id ID]
 *                  [--timeout S] [--json FILE] [--out DIR]
 *
 * Each component keeps its own DDS participant, so its own pinned writers
 * and handshake; under DDS Security they share the one identity the
 * process's configuration names (IVES_IDENTITY: deploy/ives-lab gives the
 * composition's, compose-srm-tire-plant, whose permissions are the union of
 * its services'; docs/security.md, "Composition"). Between the participants
 * of one process Cyclone DDS delivers without a socket. Each thread runs the component's own life (ives_component_run):
 * its period, its pacing, its handshake and its end status. An option that
 * one component owns (the recorder's --json and --out) goes to it alone;
 * every other to all. --logs DIR: each component's messages in
 * DIR/<name>.log, as the lone executables' stderr; else all on stderr. The
 * recorder's tables go to stdout.
 *
 * A component that fails stops its siblings (ives_lab_stop_process), which
 * end failed because of it (10 + it), and say so in their statuses: they
 * might otherwise wait for a status it never sent (a failure before it
 * joined DDS) until --timeout.
 * Exit status: 0 every component done; 2 a bad command line; 3 stopped by a
 * signal; 10 + s the run failed and the cause is service s (enum
 * ives_service): the first of these components to fail on its own, else
 * the peer they blamed; 1 the container itself failed (memory, threads, a
 * log file).
 */
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "controller_service.h"
#include "plant_service.h"
#include "recorder_service.h"
#include "road_service.h"
#include "srm_service.h"
#include "tire_service.h"

static const struct ives_component *const container_all[IVES_NSERVICES] = {
    [IVES_S_ROAD] = &ives_road_component,         [IVES_S_SRM] = &ives_srm_component,
    [IVES_S_TIRE] = &ives_tire_component,         [IVES_S_CONTROLLER] = &ives_controller_component,
    [IVES_S_PLANT] = &ives_plant_component,       [IVES_S_RECORDER] = &ives_recorder_component,
};

/* One component's thread: its arguments, where it speaks, how it ended. */
struct container_slot {
    const struct ives_component *comp;
    int argc;
    char **argv;
    struct ives_component_env env;
    pthread_t thread;
    int status;
    int order;                 /* when it ended, among its siblings: 0 first */
    atomic_int *ended;         /* how many have ended (main's) */
};

static void *container_thread(void *arg)
{
    struct container_slot *s = arg;
    s->status = ives_component_run(s->comp, s->argc, s->argv, &s->env);
    s->order = atomic_fetch_add(s->ended, 1);
    /* a component that failed leaves its siblings nothing to wait for: each
     * would otherwise wait for its status, which it may never have sent
     * (a failure before it joined DDS), until --timeout */
    if (s->status != IVES_EXIT_DONE && s->status != IVES_EXIT_STOPPED)
        ives_lab_stop_process(s->comp->self);
    return NULL;
}

static void container_usage(FILE *out)
{
    fprintf(out, "usage: ives-container --components NAME,NAME,...|all [--logs DIR] SCENARIO.ini [options of the "
                 "components]\n"
                 "  --components  the components to run, one thread each: road, srm, tire, controller, plant,\n"
                 "                recorder, or all\n"
                 "  --logs DIR    each component's messages in DIR/<name>.log (default: all on stderr)\n");
}

/* The set of --components: 0, or -1 (named on stderr). */
static int container_parse_components(const char *list, bool chosen[IVES_NSERVICES])
{
    if (strcmp(list, "all") == 0) {
        for (int s = 0; s < IVES_NSERVICES; s++)
            chosen[s] = true;
        return 0;
    }
    char buf[256];
    snprintf(buf, sizeof buf, "%s", list);
    int n = 0;
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        int found = -1;
        for (int s = 0; s < IVES_NSERVICES; s++)
            if (strcmp(tok, ives_service_name((enum ives_service)s)) == 0)
                found = s;
        if (found < 0) {
            fprintf(stderr, "ives-container: --components %s: no component \"%s\" (road, srm, tire, controller, "
                    "plant, recorder, or all)\n", list, tok);
            return -1;
        }
        if (chosen[found]) {
            fprintf(stderr, "ives-container: --components %s: \"%s\" twice\n", list, tok);
            return -1;
        }
        chosen[found] = true;
        n++;
    }
    if (n == 0) {
        fprintf(stderr, "ives-container: --components %s: no component named\n", list);
        return -1;
    }
    return 0;
}

/* Whether option a (with one value) is owned by a chosen component, and which. */
static int container_owner(const char *a, const bool chosen[IVES_NSERVICES])
{
    for (int s = 0; s < IVES_NSERVICES; s++)
        for (const char *const *o = container_all[s]->own_opts; chosen[s] && o && *o; o++)
            if (strcmp(a, *o) == 0)
                return s;
    return -1;
}

/* The container's status from its components' (the header's contract). */
static int container_status(const struct container_slot *slot, const bool chosen[IVES_NSERVICES])
{
    int own = -1, outside = -1, inside = -1;
    bool stopped = false, usage = false;
    for (int s = 0; s < IVES_NSERVICES; s++) {
        if (!chosen[s])
            continue;
        int st = slot[s].status;
        /* the first to fail on its own: the others may have failed after it */
        if (st == IVES_EXIT_FAILED && (own < 0 || slot[s].order < slot[own].order))
            own = s;
        else if (st >= IVES_EXIT_PEER && st < IVES_EXIT_PEER + IVES_NSERVICES) {
            int culprit = st - IVES_EXIT_PEER;
            if (!chosen[culprit] && outside < 0)
                outside = culprit;
            if (chosen[culprit] && inside < 0)
                inside = culprit;
        } else if (st == IVES_EXIT_STOPPED)
            stopped = true;
        else if (st == IVES_EXIT_USAGE)
            usage = true;
    }
    if (usage)
        return IVES_EXIT_USAGE;
    if (own >= 0)
        return IVES_EXIT_PEER + own;
    if (outside >= 0)
        return IVES_EXIT_PEER + outside;
    if (inside >= 0)
        return IVES_EXIT_PEER + inside;
    return stopped ? IVES_EXIT_STOPPED : IVES_EXIT_DONE;
}

int main(int argc, char **argv)
{
    bool chosen[IVES_NSERVICES] = {false};
    const char *logs = NULL, *list = NULL;
    char **rest = calloc((size_t)argc + 1, sizeof *rest);
    struct container_slot slot[IVES_NSERVICES];
    memset(slot, 0, sizeof slot);
    atomic_int ended = 0;
    int rc = IVES_EXIT_FAILED, n_rest = 0, started = 0;
    if (!rest) {
        fprintf(stderr, "ives-container: out of memory\n");
        return IVES_EXIT_FAILED;
    }
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
            container_usage(stdout);
            rc = IVES_EXIT_DONE;
            goto out_free_rest;
        }
        if (strcmp(argv[i], "--components") == 0 || strcmp(argv[i], "--logs") == 0) {
            if (i + 1 >= argc) {
                fprintf(stderr, "ives-container: %s needs a value\n", argv[i]);
                container_usage(stderr);
                rc = IVES_EXIT_USAGE;
                goto out_free_rest;
            }
            if (strcmp(argv[i], "--components") == 0)
                list = argv[++i];
            else
                logs = argv[++i];
            continue;
        }
        rest[n_rest++] = argv[i];
    }
    if (!list || container_parse_components(list, chosen) < 0) {
        if (!list)
            fprintf(stderr, "ives-container: --components is required\n");
        container_usage(stderr);
        rc = IVES_EXIT_USAGE;
        goto out_free_rest;
    }
    struct ives_err err = {{0}, 0};
    if (ives_lab_signals_init(&err) < 0) {
        fprintf(stderr, "ives-container: %s\n", err.msg);
        goto out_free_rest;
    }
    for (int s = 0; s < IVES_NSERVICES; s++) {
        if (!chosen[s])
            continue;
        struct container_slot *c = &slot[s];
        c->comp = container_all[s];
        c->ended = &ended;
        c->argv = calloc((size_t)n_rest + 2, sizeof *c->argv);
        if (!c->argv) {
            fprintf(stderr, "ives-container: out of memory\n");
            goto out_close;
        }
        c->argv[c->argc++] = argv[0];
        for (int i = 0; i < n_rest; i++) {
            int owner = container_owner(rest[i], chosen);
            if (owner >= 0 && i + 1 < n_rest) {
                if (owner == s) {
                    c->argv[c->argc++] = rest[i];
                    c->argv[c->argc++] = rest[i + 1];
                }
                i++;
                continue;
            }
            c->argv[c->argc++] = rest[i];
        }
        c->env.out = stdout;
        c->env.log = stderr;
        if (logs) {
            char path[4096];
            snprintf(path, sizeof path, "%s/%s.log", logs, ives_service_name((enum ives_service)s));
            c->env.log = fopen(path, "w");
            if (!c->env.log) {
                perror(path);
                goto out_close;
            }
            setvbuf(c->env.log, NULL, _IOLBF, 0);
        }
    }
    for (int s = 0; s < IVES_NSERVICES; s++) {
        if (!chosen[s])
            continue;
        if (pthread_create(&slot[s].thread, NULL, container_thread, &slot[s]) != 0) {
            fprintf(stderr, "ives-container: cannot start the thread of the %s\n",
                    ives_service_name((enum ives_service)s));
            /* the threads started see no peers, and end at --timeout */
            break;
        }
        started |= 1 << s;
    }
    for (int s = 0; s < IVES_NSERVICES; s++)
        if (started & (1 << s))
            pthread_join(slot[s].thread, NULL);
    rc = started == 0 ? IVES_EXIT_FAILED : container_status(slot, chosen);
    for (int s = 0; s < IVES_NSERVICES; s++)
        if (chosen[s] && !(started & (1 << s)))
            rc = IVES_EXIT_FAILED;

out_close:
    for (int s = IVES_NSERVICES - 1; s >= 0; s--) {
        if (slot[s].env.log && slot[s].env.log != stderr)
            fclose(slot[s].env.log);
        free(slot[s].argv);
    }
out_free_rest:
    free(rest);
    fflush(stdout);
    return rc;
}
