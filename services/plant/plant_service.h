/*
 * plant_service: the plant component of the lab, the quarter cars and the wheel (eqs. 10, 19-21)
 * (plant_service.c). ives-plant runs it alone in its process, ives-container
 * beside others (docs/architecture.md, "Components and deployments").
 */
#ifndef PLANT_SERVICE_H
#define PLANT_SERVICE_H

#include "ives_service.h"

extern const struct ives_component ives_plant_component;

#endif
