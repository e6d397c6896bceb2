# tire model: pure physics, no DDS, unit-tested on its own.
add_library(ives_tire STATIC tire_model.c)
target_include_directories(ives_tire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_tire PUBLIC ives_common m)

# The tire component of the lab (tire_service.c: its steps; common/lab: DDS),
# and ives-tire, which runs it alone in its process (main.c).
add_library(ives_tire_component STATIC tire_service.c)
target_link_libraries(ives_tire_component PUBLIC ives_tire ives_scenario ives_lab)
add_executable(ives-tire main.c)
target_link_libraries(ives-tire PRIVATE ives_tire_component)
