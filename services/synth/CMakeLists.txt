# The offline design: the LMI layer over CSDP, the loop analysis and the
# H-infinity synthesis of eqs. 31-34 (ives_synth), and ives-synth, which
# also checks gains files on simulated runs (ives_sim).
add_library(ives_synth STATIC lmi_sdp.c loop_analysis.c synth_model.c)
target_include_directories(ives_synth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_synth PUBLIC ives_plant ives_tire ives_scenario
  PkgConfig::LAPACKE sdp lapack blas m)

add_executable(ives-synth synth_main.c)
target_link_libraries(ives-synth PRIVATE ives_synth ives_sim)
