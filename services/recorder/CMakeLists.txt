# ives-recorder: subscribes to every topic; CSV per topic, results as ives-sim.
add_executable(ives-recorder main.c recorder_csv.c recorder_rt.c)
target_link_libraries(ives-recorder PRIVATE ives_scenario ives_lab)

# ives-sweep-report: the latency sweep's table, JSON and plot (deploy/ives-lab sweep).
add_executable(ives-sweep-report sweep_main.c)
target_link_libraries(ives-sweep-report PRIVATE ives_scenario)
