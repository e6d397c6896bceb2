# srm model: pure physics, no DDS, unit-tested on its own.
add_library(ives_srm STATIC srm_model.c)
target_include_directories(ives_srm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_srm PUBLIC ives_common m)

# Fig. 3a,b: T_mean and T_std over the turn-on/turn-off angles.
add_executable(ives-srm-sweep srm_sweep_main.c)
target_link_libraries(ives-srm-sweep PRIVATE ives_srm ives_scenario)

# The srm component of the lab (srm_service.c: its steps; common/lab: DDS),
# and ives-srm, which runs it alone in its process (main.c).
add_library(ives_srm_component STATIC srm_service.c)
target_link_libraries(ives_srm_component PUBLIC ives_srm ives_scenario ives_lab)
add_executable(ives-srm main.c)
target_link_libraries(ives-srm PRIVATE ives_srm_component)
