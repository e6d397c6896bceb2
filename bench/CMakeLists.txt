# Benchmarks are not tests: run them by hand (docs/performance.md).
find_package(Threads REQUIRED)
add_executable(ives-bench ives_bench.c)
target_link_libraries(ives-bench PRIVATE ives_sim Threads::Threads)
