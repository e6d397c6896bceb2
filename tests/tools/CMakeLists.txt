# Test tools (not services): ives-intruder, the extra program on the lab's
# host of docs/security.md, which the security and pinned-writer tests run
# against a lab. It links the IDL library and the lab's table of names.
add_executable(ives-intruder ives_intruder.c)
target_link_libraries(ives-intruder PRIVATE ives_lab m)
