/*
 * ives-road: the road component (road_service.c) alone in its process.
 */
#include "road_service.h"

int main(int argc, char **argv)
{
    return ives_component_main(argc, argv, &ives_road_component);
}
