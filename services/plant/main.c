/*
 * ives-plant: the plant component (plant_service.c) alone in its process.
 */
#include "plant_service.h"

int main(int argc, char **argv)
{
    return ives_component_main(argc, argv, &ives_plant_component);
}
