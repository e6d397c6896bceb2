# The recorder component (recorder_service.c: every topic; CSV per topic,
# results as ives-sim), and ives-recorder, which runs it alone (main.c).
add_library(ives_recorder_component STATIC recorder_service.c recorder_take.c recorder_csv.c recorder_rt.c)
target_include_directories(ives_recorder_component PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_recorder_component PUBLIC ives_scenario ives_lab)
add_executable(ives-recorder main.c)
target_link_libraries(ives-recorder PRIVATE ives_recorder_component)

# ives-sweep-report: the latency sweep's table, JSON and plot (deploy/ives-lab sweep).
add_executable(ives-sweep-report sweep_main.c)
target_link_libraries(ives-sweep-report PRIVATE ives_scenario)
