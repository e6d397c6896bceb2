# Fuzz harnesses (tests/fuzz/fuzz_<x>.c, one LLVMFuzzerTestOneInput each).
# In the sanitizer build (IVES_SANITIZE, gcc) each is linked with the replay
# main() and a CTest replays its seed corpus and every crash ever found
# (corpus/<x>/, crashes/<x>/). With IVES_FUZZ (clang, bench/fuzz.sh) each is
# linked with libFuzzer instead, to search for new inputs.
set(IVES_FUZZ_HARNESSES scenario gains road_csv)
foreach(x ${IVES_FUZZ_HARNESSES})
  if(IVES_FUZZ)
    add_executable(fuzz_${x} fuzz_${x}.c)
    target_link_options(fuzz_${x} PRIVATE -fsanitize=fuzzer)
  elseif(IVES_SANITIZE)
    add_executable(fuzz_${x} fuzz_${x}.c fuzz_replay.c)
    add_test(NAME fuzz_replay_${x} COMMAND fuzz_${x} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${x}
      ${CMAKE_CURRENT_SOURCE_DIR}/crashes/${x})
    set_tests_properties(fuzz_replay_${x} PROPERTIES TIMEOUT 120)
  else()
    continue()
  endif()
  target_link_libraries(fuzz_${x} PRIVATE ives_road ives_scenario ives_common)
endforeach()
