# ives_sim: every model coupled in one process (the reference run); the only
# place that couples them. ives-sim is its command line.
find_package(Threads REQUIRED)
add_library(ives_sim STATIC sim_runner.c)
target_include_directories(ives_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_sim PUBLIC ives_plant ives_tire ives_road ives_srm ives_controller
  ives_scenario Threads::Threads m)
add_executable(ives-sim main.c)
target_link_libraries(ives-sim PRIVATE ives_sim)
