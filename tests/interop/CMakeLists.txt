# The cross-vendor test of docs/protocol.md: the lab's controller on
# eProsima Fast DDS (Debian's libfastrtps-dev and fastddsgen, which
# deploy/setup.sh installs), its types generated here from idl/ives.idl.
# Without Fast DDS the program is not built and the test says so and is
# skipped (exit 77).
find_package(fastcdr QUIET)
find_package(fastrtps QUIET)
find_program(IVES_FASTDDSGEN fastddsgen)
include(CheckLanguage)
check_language(CXX)
set(IVES_FASTDDS 0)
if(fastcdr_FOUND AND fastrtps_FOUND AND IVES_FASTDDSGEN AND CMAKE_CXX_COMPILER)
  enable_language(CXX)
  set(gen ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen)
  set(gen_files ${gen}/ives.cxx ${gen}/ivesPubSubTypes.cxx)
  add_custom_command(OUTPUT ${gen_files} ${gen}/ives.h ${gen}/ivesPubSubTypes.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
    COMMAND ${CMAKE_COMMAND} -DIN=${PROJECT_SOURCE_DIR}/idl/ives.idl -DOUT=${gen}/ives.idl
            -P ${CMAKE_CURRENT_SOURCE_DIR}/inline_constants.cmake
    COMMAND ${IVES_FASTDDSGEN} -replace -d ${gen} ${gen}/ives.idl
    DEPENDS ${PROJECT_SOURCE_DIR}/idl/ives.idl ${CMAKE_CURRENT_SOURCE_DIR}/inline_constants.cmake
    COMMENT "fastddsgen: the Fast DDS types of idl/ives.idl"
    VERBATIM)
  # fastddsgen's code is not ours to keep warning-free
  set_source_files_properties(${gen_files} PROPERTIES COMPILE_OPTIONS "-w")
  add_executable(ives-fastdds-controller fastdds_controller.cpp ${gen_files})
  set_target_properties(ives-fastdds-controller PROPERTIES CXX_STANDARD 14 CXX_STANDARD_REQUIRED ON)
  target_include_directories(ives-fastdds-controller SYSTEM PRIVATE ${gen})
  target_link_libraries(ives-fastdds-controller PRIVATE fastrtps fastcdr PkgConfig::CJSON)
  set(IVES_FASTDDS 1)
else()
  message(STATUS "Fast DDS (libfastrtps-dev, fastddsgen) or a C++ compiler not found: "
                 "interop_fastdds_controller will be skipped")
endif()
add_test(NAME interop_fastdds_controller COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_fastdds_controller.sh)
set_tests_properties(interop_fastdds_controller PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77
  ENVIRONMENT "IVES_SOURCE_DIR=${PROJECT_SOURCE_DIR};IVES_BIN=${CMAKE_BINARY_DIR}/bin;IVES_FASTDDS=${IVES_FASTDDS};XDG_CACHE_HOME=${CMAKE_BINARY_DIR}/test-cache")
