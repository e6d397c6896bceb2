/*
 * ives-srm: the srm component (srm_service.c) alone in its process.
 */
#include "srm_service.h"

int main(int argc, char **argv)
{
    return ives_component_main(argc, argv, &ives_srm_component);
}
