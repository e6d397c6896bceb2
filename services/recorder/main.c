/*
 * ives-recorder: the recorder component (recorder_service.c) alone in its process.
 */
#include "recorder_service.h"

int main(int argc, char **argv)
{
    return ives_component_main(argc, argv, &ives_recorder_component);
}
