/*
 * ives-controller: the controller component (controller_service.c) alone in its process.
 */
#include "controller_service.h"

int main(int argc, char **argv)
{
    return ives_component_main(argc, argv, &ives_controller_component);
}
