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
# IVES_SANITIZED tells the real-time tests that wall-clock timing is not
# representative (the sanitizers slow every process several times over).
if(IVES_SANITIZE)
  set(IVES_SANITIZED 1)
else()
  set(IVES_SANITIZED 0)
endif()
file(GLOB IVES_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_*.sh)
# The secure lab's default PKI (deploy/ives-lab) is made once per build
# tree, in its test-cache/, not in the user's own cache.
foreach(src ${IVES_CLI_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME cli_${name} COMMAND sh ${src})
  set_tests_properties(cli_${name} PROPERTIES TIMEOUT 300
    ENVIRONMENT "IVES_SOURCE_DIR=${PROJECT_SOURCE_DIR};IVES_BIN=${CMAKE_BINARY_DIR}/bin;IVES_SANITIZED=${IVES_SANITIZED};XDG_CACHE_HOME=${CMAKE_BINARY_DIR}/test-cache")
  # Real-time runs measure wall-clock timing: they run alone, not beside
  # other tests on the same cores.
  if(name MATCHES "^test_rt_|^test_netem")
    set_tests_properties(cli_${name} PROPERTIES RUN_SERIAL TRUE)
  endif()
  # The direct design (NLopt over simulated seeds) reproduced bit for bit:
  # 168 s in the plain build on this 2-core machine (270 s beside the suite
  # before the plant's integrator became the explicit Runge-Kutta), and
  # past 300 s under the sanitizers
  if(name STREQUAL "test_direct")
    set_tests_properties(cli_${name} PROPERTIES TIMEOUT 1500)
  endif()
  # The lab across 3 namespace hosts: about 70 s in the plain build, several
  # times that under the sanitizers
  if(name STREQUAL "test_rt_hosts")
    set_tests_properties(cli_${name} PROPERTIES TIMEOUT 900)
  endif()
  # The accuracy rule against a tight reference: 30-60 s in the plain build,
  # several times that under the sanitizers
  if(name STREQUAL "test_accuracy")
    set_tests_properties(cli_${name} PROPERTIES TIMEOUT 900)
  endif()
  # 77: this host cannot run it (deploy/ives-netem: no netem, no
  # namespaces; test_rt_hosts: not root), or could not keep real time in 3 runs (tests/cli/lib.sh,
  # rt_try)
  if(name MATCHES "^test_rt_|^test_netem")
    set_tests_properties(cli_${name} PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endforeach()

# The real-time tests whose processes all stay controllable run again with
# the physics (srm, tire, plant) composed in one ives-container
# (lib.sh, IVES_TEST_COMPOSE). The others stop or kill one physics process,
# which in a container would stop its siblings too.
foreach(name test_rt_run test_rt_lockstep test_rt_injection test_rt_controller_loss)
  add_test(NAME cli_${name}_composed COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/${name}.sh)
  set_tests_properties(cli_${name}_composed PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
    ENVIRONMENT "IVES_SOURCE_DIR=${PROJECT_SOURCE_DIR};IVES_BIN=${CMAKE_BINARY_DIR}/bin;IVES_SANITIZED=${IVES_SANITIZED};XDG_CACHE_HOME=${CMAKE_BINARY_DIR}/test-cache;IVES_TEST_COMPOSE=srm,tire,plant")
endforeach()

# Tools the command-line tests run beside the lab (tests/tools/).
add_subdirectory(tools)

# Fuzz harnesses: replayed in the sanitizer build, fuzzed by bench/fuzz.sh.
add_subdirectory(fuzz)
add_subdirectory(interop)
