# Shared code: errors, exchanged signals, scenario/config, results output.
file(GLOB IVES_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(ives_common STATIC ${IVES_COMMON_SOURCES})
target_include_directories(ives_common PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/services/road
  ${PROJECT_SOURCE_DIR}/services/srm
  ${PROJECT_SOURCE_DIR}/services/tire
  ${PROJECT_SOURCE_DIR}/services/plant
  ${PROJECT_SOURCE_DIR}/services/controller)
target_link_libraries(ives_common PUBLIC PkgConfig::INIH PkgConfig::CJSON m)
add_subdirectory(lab)
