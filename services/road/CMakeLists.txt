# road model: pure physics, no DDS, unit-tested on its own.
add_library(ives_road STATIC road_model.c)
target_include_directories(ives_road PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_road PUBLIC ives_common m)

# ives-road: the road service of the lab (main.c: its loop; common/lab: DDS).
add_executable(ives-road main.c)
target_link_libraries(ives-road PRIVATE ives_road ives_scenario ives_lab)
