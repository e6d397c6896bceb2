/*
 * ives_lab_qos: the QoS of every lab reader and writer (docs/topics.md),
 * for the lab's own modules and for a tool that must match the lab's
 * endpoints (tests/tools/ives_intruder.c).
 */
#ifndef IVES_LAB_QOS_H
#define IVES_LAB_QOS_H

#include <stdint.h>

#include "dds/dds.h"

/* Reliable (a full history blocks a write for 10 s at most), automatic
 * liveliness with a 1 s lease, and the given history and durability; the
 * caller deletes it. */
dds_qos_t *lab_qos(dds_history_kind_t history, int32_t depth, dds_durability_kind_t durability);

#endif
