/*
 * road_service: the road component of the lab, the road: ISO 8608 windows ahead of the wheel (eq. 11)
 * (road_service.c). ives-road runs it alone in its process, ives-container
 * beside others (docs/architecture.md, "Components and deployments").
 */
#ifndef ROAD_SERVICE_H
#define ROAD_SERVICE_H

#include "ives_service.h"

extern const struct ives_component ives_road_component;

#endif
