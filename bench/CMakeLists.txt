# Benchmarks are not tests: run them by hand (docs/performance.md).
find_package(Threads REQUIRED)
add_executable(ives-bench ives_bench.c)
target_link_libraries(ives-bench PRIVATE ives_sim Threads::Threads)

# Every figure of docs/model.md that no test or run prints (docs/model.md).
add_executable(ives-model-facts model_facts.c)
target_link_libraries(ives-model-facts PRIVATE ives_sim)
