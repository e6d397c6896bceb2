# ives-container: chosen components of the lab in one process, one thread each.
add_executable(ives-container main.c)
target_link_libraries(ives-container PRIVATE ives_road_component ives_srm_component ives_tire_component
  ives_controller_component ives_plant_component ives_recorder_component)
