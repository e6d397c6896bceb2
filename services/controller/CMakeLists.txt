# controller model: pure physics, no DDS, unit-tested on its own; plus the LMI
# layer over CSDP and the loop analysis used by the synthesis.
set(IVES_CONTROLLER_SOURCES controller_model.c)
foreach(src lmi_sdp.c loop_analysis.c)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
    list(APPEND IVES_CONTROLLER_SOURCES ${src})
  endif()
endforeach()
add_library(ives_controller STATIC ${IVES_CONTROLLER_SOURCES})
target_include_directories(ives_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_controller PUBLIC ives_common PkgConfig::LAPACKE sdp lapack blas m)

# H-infinity synthesis from eqs. 31-34 (needs the plant and tyre models).
add_library(ives_synth STATIC synth_model.c)
target_link_libraries(ives_synth PUBLIC ives_controller ives_plant ives_tire ives_common
  PkgConfig::LAPACKE m)

add_executable(ives-synth synth_main.c)
target_link_libraries(ives-synth PRIVATE ives_synth ives_sim)

# ives-controller: the controller service of the lab (main.c: its loop; common/lab: DDS).
add_executable(ives-controller main.c)
target_link_libraries(ives-controller PRIVATE ives_lab ives_sim)
