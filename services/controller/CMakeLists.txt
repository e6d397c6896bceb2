# controller model: pure physics, no DDS, unit-tested on its own.
add_library(ives_controller STATIC controller_model.c)
target_include_directories(ives_controller PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_controller PUBLIC ives_common m)
