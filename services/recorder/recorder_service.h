/*
 * recorder_service: the recorder component of the lab, the recorder: topic CSVs, tables and results as ives-sim
 * (recorder_service.c). ives-recorder runs it alone in its process, ives-container
 * beside others (docs/architecture.md, "Components and deployments").
 */
#ifndef RECORDER_SERVICE_H
#define RECORDER_SERVICE_H

#include "ives_service.h"

extern const struct ives_component ives_recorder_component;

#endif
