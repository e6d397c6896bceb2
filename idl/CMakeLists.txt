# The lab's topics (ives.idl), compiled once by idlc into ives_topics, the
# one IDL library that every lab executable links.
idlc_generate(TARGET ives_topics_generated FILES ${CMAKE_CURRENT_SOURCE_DIR}/ives.idl)
add_library(ives_topics STATIC)
# PRIVATE: the generated sources are compiled here once, not in every user.
target_link_libraries(ives_topics PRIVATE ives_topics_generated)
target_link_libraries(ives_topics PUBLIC CycloneDDS::ddsc)
get_target_property(IVES_TOPICS_INCLUDE ives_topics_generated INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(ives_topics PUBLIC ${IVES_TOPICS_INCLUDE})
# idlc's output is not ours to keep -Wpedantic clean.
target_compile_options(ives_topics PRIVATE -Wno-pedantic -Wno-missing-field-initializers)
