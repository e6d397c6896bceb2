# tire model: pure physics, no DDS, unit-tested on its own.
add_library(ives_tire STATIC tire_model.c)
target_include_directories(ives_tire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_tire PUBLIC ives_common m)

# ives-tire: the tire service of the lab (main.c: its loop; common/lab: DDS).
add_executable(ives-tire main.c)
target_link_libraries(ives-tire PRIVATE ives_tire ives_scenario ives_lab)
