# road model: pure physics, no DDS, unit-tested on its own.
add_library(ives_road STATIC road_model.c)
target_include_directories(ives_road PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_road PUBLIC ives_common m)

# The road component of the lab (road_service.c: its steps; common/lab: DDS),
# and ives-road, which runs it alone in its process (main.c).
add_library(ives_road_component STATIC road_service.c)
target_link_libraries(ives_road_component PUBLIC ives_road ives_scenario ives_lab)
add_executable(ives-road main.c)
target_link_libraries(ives-road PRIVATE ives_road_component)
