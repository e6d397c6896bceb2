/*
 * srm_service: the srm component of the lab, the 8/6 SRM in-wheel motor and its speed loop (eqs. 1-9)
 * (srm_service.c). ives-srm runs it alone in its process, ives-container
 * beside others (docs/architecture.md, "Components and deployments").
 */
#ifndef SRM_SERVICE_H
#define SRM_SERVICE_H

#include "ives_service.h"

extern const struct ives_component ives_srm_component;

#endif
