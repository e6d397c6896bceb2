# The offline design: the LMI layer over CSDP, the loop analysis, the
# H-infinity synthesis of eqs. 31-34 and the direct design with the exact
# delay over NLopt, refined on simulated runs (ives_synth); and ives-synth,
# which also checks gains files on simulated runs.
add_library(ives_synth STATIC lmi_sdp.c loop_analysis.c synth_model.c synth_direct.c)
target_include_directories(ives_synth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_synth PUBLIC ives_sim ives_plant ives_tire ives_road ives_scenario
  PkgConfig::LAPACKE PkgConfig::NLOPT sdp lapack blas m)

add_executable(ives-synth synth_main.c)
target_link_libraries(ives-synth PRIVATE ives_synth)
