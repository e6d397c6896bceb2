# The ground floor: errors, time, arrays, config parsing, the exchanged
# signals and the models' parameter structs. It includes nothing above it.
add_library(ives_common STATIC
  ives_array.c ives_clock.c ives_config.c ives_err.c ives_file.c ives_hist.c ives_num.c ives_rng.c ives_seq.c ives_signals.c ives_wk.c)
target_include_directories(ives_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_common PUBLIC m)
add_subdirectory(scenario)
add_subdirectory(lab)
