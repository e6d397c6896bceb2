/*
 * ives-tire: the tire component (tire_service.c) alone in its process.
 */
#include "tire_service.h"

int main(int argc, char **argv)
{
    return ives_component_main(argc, argv, &ives_tire_component);
}
