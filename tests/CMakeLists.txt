# Every tests/unit/test_*.c is one CTest executable linked against all models,
# the scenario floor, the reference runner, the synthesis and the lab layer.
file(GLOB IVES_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.c)
foreach(src ${IVES_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/unit/ives_test.c)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit)
  target_link_libraries(${name} PRIVATE ives_lab ives_synth ives_sim ives_plant ives_tire ives_road
    ives_srm ives_controller ives_scenario ives_common PkgConfig::FFTW3 PkgConfig::LAPACKE)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 120
    ENVIRONMENT "IVES_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()

# Command-line tests (tests/cli/*.sh): the executables as a user runs them.
file(GLOB IVES_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.sh)
foreach(src ${IVES_CLI_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME cli_${name} COMMAND sh ${src})
  set_tests_properties(cli_${name} PROPERTIES TIMEOUT 300
    ENVIRONMENT "IVES_SOURCE_DIR=${PROJECT_SOURCE_DIR};IVES_BIN=${CMAKE_BINARY_DIR}/bin")
endforeach()
