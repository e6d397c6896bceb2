/*
 * ives_lab_qos: the QoS of every lab reader and writer (docs/topics.md),
 * for the lab's own modules and for a tool that must match the lab's
 * endpoints (tests/tools/ives_intruder.c).
 */
#ifndef IVES_LAB_QOS_H
#define IVES_LAB_QOS_H

#include <stdbool.h>
#include <stdint.h>

#include "dds/dds.h"

/* Reliable (a full history blocks a write for 10 s at most), automatic
 * liveliness with a 1 s lease, and the given history and durability; the
 * caller deletes it. */
dds_qos_t *lab_qos(dds_history_kind_t history, int32_t depth, dds_durability_kind_t durability);
/* The status topic's, transient-local: a writer keeps its last state (what a
 * process that starts late learns), a reader keeps every sample until it is
 * taken. The instance is (run_id, service), not the writer, so a reader
 * that kept only the last would let any writer's status displace another's
 * before it was taken: a forged one the plant's READY, or the plant's next
 * one a forged one. The caller deletes it. */
dds_qos_t *lab_status_qos(bool reader);

#endif
