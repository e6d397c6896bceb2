/*
 * tire_service: the tire component of the lab, the frequency-compatible tyre (eqs. 12-18)
 * (tire_service.c). ives-tire runs it alone in its process, ives-container
 * beside others (docs/architecture.md, "Components and deployments").
 */
#ifndef TIRE_SERVICE_H
#define TIRE_SERVICE_H

#include "ives_service.h"

extern const struct ives_component ives_tire_component;

#endif
