/*
 * ives_lab_qos: the QoS of every lab reader and writer (ives_lab_qos.h,
 * docs/topics.md).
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

/* Every lab writer and reader is reliable and automatic-liveliness; the data
 * topics keep all in lockstep and a bounded last N in real time (volatile),
 * the status writer keeps its last and its reader all (transient-local).
 * Every one writes and accepts XCDR1 only, set here rather than left to the
 * vendor's default: it is what Cyclone DDS 0.10 writes for these @final
 * types anyway, and the only representation eProsima Fast DDS 2.9 reads
 * (docs/protocol.md). */
dds_qos_t *lab_qos(dds_history_kind_t history, int32_t depth, dds_durability_kind_t durability)
{
    dds_qos_t *q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, LAB_MAX_BLOCKING_NS);
    dds_qset_history(q, history, depth);
    dds_qset_durability(q, durability);
    dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, LAB_LEASE_NS);
    const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
    dds_qset_data_representation(q, 1, xcdr1);
    return q;
}

dds_qos_t *lab_status_qos(bool reader)
{
    return reader ? lab_qos(DDS_HISTORY_KEEP_ALL, 0, DDS_DURABILITY_TRANSIENT_LOCAL)
                  : lab_qos(DDS_HISTORY_KEEP_LAST, 1, DDS_DURABILITY_TRANSIENT_LOCAL);
}
