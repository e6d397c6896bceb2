/*
 * ives_lab_signals: SIGINT and SIGTERM for the lab (ives_lab.h): blocked in
 * every thread, taken by one sigwait thread, which triggers the guard
 * condition of every service of the process (a container runs several) so
 * that their waits end at once.
 */
#include "ives_lab.h"
#include <stddef.h>
#include <inttypes.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "dds/dds.h"
#include "ives.h"
#include "ives_array.h"
#include "ives_clock.h"
#include "ives_lab_node.h"
#include "ives_num.h"
#include "ives_lab_topics.h"
#include "ives_scenario.h"

/* A signal is the process's, and so is this state: the signal taken, and
 * the guard condition of each service of the process (a container runs
 * several) that the sigwait thread triggers, 0 in a free slot. */
#define LAB_GUARDS 8
static atomic_int lab_signal_received;
static atomic_int lab_guards[LAB_GUARDS];

void lab_guard_register(dds_entity_t gc)
{
    for (int i = 0; i < LAB_GUARDS; i++) {
        int free_slot = 0;
        if (atomic_compare_exchange_strong(&lab_guards[i], &free_slot, (int)gc))
            return;
    }
    /* more services than slots: this one hears of a signal at its next tick
     * (every wait also polls lab_signalled) */
}

void lab_guard_unregister(dds_entity_t gc)
{
    for (int i = 0; i < LAB_GUARDS; i++) {
        int mine = (int)gc;
        if (atomic_compare_exchange_strong(&lab_guards[i], &mine, 0))
            return;
    }
}

/* Wakes every service of the process: the guard conditions registered. */
static void lab_guards_trigger(void)
{
    for (int i = 0; i < LAB_GUARDS; i++) {
        dds_entity_t gc = (dds_entity_t)atomic_load(&lab_guards[i]);
        if (gc > 0)
            (void)dds_set_guardcondition(gc, true);
    }
}

static void *lab_signal_thread(void *arg)
{
    sigset_t *set = arg;
    for (;;) {
        int sig = 0;
        if (sigwait(set, &sig) != 0)
            continue;
        atomic_store(&lab_signal_received, sig);
        lab_guards_trigger();
    }
    return NULL;
}

int ives_lab_signals_init(struct ives_err *err)
{
    static sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    /* A shell starts background jobs with SIGINT ignored, and an ignored
     * signal is discarded even when blocked: restore the default so that
     * sigwait sees it. Blocked here, before Cyclone starts its threads, so
     * only the sigwait thread ever sees them. */
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    if (pthread_sigmask(SIG_BLOCK, &set, NULL) != 0)
        return ives_err_set(err, "pthread_sigmask failed");
    pthread_t th;
    if (pthread_create(&th, NULL, lab_signal_thread, &set) != 0)
        return ives_err_set(err, "cannot start the signal thread");
    pthread_detach(th);
    return 0;
}

bool lab_signalled(void)
{
    return atomic_load(&lab_signal_received) != 0;
}

/* Whether a peer's STOPPED is this process's own Ctrl-C, seen first through
 * the peer: the signal to the whole process group may arrive a moment later. */
bool lab_signal_follows(void)
{
    for (int i = 0; i < 4 && !lab_signalled(); i++) {
        struct timespec ts = {0, 25000000};
        nanosleep(&ts, NULL);
    }
    return lab_signalled();
}

/* The sigwait thread stores the signal's number; a stop of the process
 * (ives_lab_stop_process) stores -1 - the failed service, which no signal
 * has. */
void ives_lab_stop_process(enum ives_service failed)
{
    int none = 0;
    /* the first failure is the one told: a signal, or an earlier stop, stays */
    (void)atomic_compare_exchange_strong(&lab_signal_received, &none, -1 - (int)failed);
    lab_guards_trigger();
}

bool ives_lab_stopped_by_process(enum ives_service *failed)
{
    int v = atomic_load(&lab_signal_received);
    if (v >= 0)
        return false;
    *failed = (enum ives_service)(-1 - v);
    return true;
}
