# plant model: quarter-car structures (eqs. 19-21) and wheel rotation (eq. 10),
# integrated with SUNDIALS (ARKODE ERKStep, or CVODE BDF). Pure, no DDS.
add_library(ives_plant STATIC plant_model.c)
target_include_directories(ives_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_plant PUBLIC ives_common
  SUNDIALS::arkode SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense m)

# The plant component of the lab (plant_service.c: its steps; common/lab: DDS),
# and ives-plant, which runs it alone in its process (main.c).
add_library(ives_plant_component STATIC plant_service.c)
target_link_libraries(ives_plant_component PUBLIC ives_plant ives_scenario ives_lab)
add_executable(ives-plant main.c)
target_link_libraries(ives-plant PRIVATE ives_plant_component)
