# ives_sim: the lab's components coupled in one process on the in-process
# transport (the reference run). ives-sim is its command line.
find_package(Threads REQUIRED)
add_library(ives_sim STATIC sim_runner.c)
target_include_directories(ives_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_sim PUBLIC ives_plant_component ives_tire_component ives_road_component
  ives_srm_component ives_controller_component ives_lab ives_scenario Threads::Threads m)
add_executable(ives-sim main.c sim_runs.c)
target_link_libraries(ives-sim PRIVATE ives_sim PkgConfig::CJSON)
