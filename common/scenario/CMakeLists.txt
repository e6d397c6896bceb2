# The scenario floor: the scenario keys and runs, the one command-line
# parser, the one check of a scenario before anything starts, gains files,
# the exchange constants, run results and RMS, and the report writer
# (tables, JSON, CSV, spectra, figures). Stands on common/ only.
add_library(ives_scenario STATIC
  ives_args.c ives_exchange.c ives_gains.c ives_latency.c ives_prepare.c ives_report.c
  ives_run_result.c ives_scenario.c)
target_include_directories(ives_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(ives_scenario PUBLIC ives_common PkgConfig::CJSON PkgConfig::FFTW3 Threads::Threads m)
