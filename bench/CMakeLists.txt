# Benchmarks are not tests: run them by hand (docs/performance.md).
add_executable(ives-bench ives_bench.c)
target_link_libraries(ives-bench PRIVATE ives_sim)

# Every figure of docs/model.md that no test or run prints (docs/model.md).
add_executable(ives-model-facts model_facts.c)
target_link_libraries(ives-model-facts PRIVATE ives_plant ives_tire ives_road ives_srm ives_scenario)
