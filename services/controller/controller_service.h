/*
 * controller_service: the controller component of the lab, the delayed state feedback of the ass_dvas runs
 * (controller_service.c). ives-controller runs it alone in its process, ives-container
 * beside others (docs/architecture.md, "Components and deployments").
 */
#ifndef CONTROLLER_SERVICE_H
#define CONTROLLER_SERVICE_H

#include "ives_service.h"

extern const struct ives_component ives_controller_component;

#endif
