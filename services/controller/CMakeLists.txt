# controller model: the delayed state feedback of eq. 29, pure, no DDS,
# unit-tested on its own. The offline design is in services/synth.
add_library(ives_controller STATIC controller_model.c)
target_include_directories(ives_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_controller PUBLIC ives_common m)

# The controller component of the lab (controller_service.c: its steps; common/lab: DDS),
# and ives-controller, which runs it alone in its process (main.c).
add_library(ives_controller_component STATIC controller_service.c)
target_link_libraries(ives_controller_component PUBLIC ives_controller ives_scenario ives_lab)
add_executable(ives-controller main.c)
target_link_libraries(ives-controller PRIVATE ives_controller_component)
