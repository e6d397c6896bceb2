# The examples of docs/protocol.md, built and run by the tests: a
# controller of one's own on Cyclone DDS (external_controller.c), which uses
# the lab's IDL library and nothing else of the project.
add_executable(ives-example-controller external_controller.c)
target_link_libraries(ives-example-controller PRIVATE ives_topics PkgConfig::CJSON)
