# libFuzzer target for the kiosk's events file parser (firmware/kiosk_events.c).
# cmake -DVL_FUZZ=ON -DCMAKE_C_COMPILER=clang; then: fuzz_events -dict=fuzz/events.dict fuzz/corpus/events
if(VL_FUZZ AND NOT VL_CORE_ONLY)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VL_FUZZ needs clang: -DCMAKE_C_COMPILER=clang")
  endif()
  # the parser is compiled in, so that it carries the fuzzer's coverage instrumentation
  add_executable(fuzz_events ${CMAKE_SOURCE_DIR}/fuzz/fuzz_events.c
                 ${CMAKE_SOURCE_DIR}/firmware/kiosk_events.c)
  target_include_directories(fuzz_events PRIVATE ${CMAKE_SOURCE_DIR}/firmware ${CMAKE_SOURCE_DIR}/src
                                             ${CMAKE_SOURCE_DIR}/io)
  target_compile_options(fuzz_events PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(fuzz_events PRIVATE -fsanitize=fuzzer,address,undefined)
  add_test(NAME events_fuzz_seeds
           COMMAND fuzz_events -runs=0 ${CMAKE_SOURCE_DIR}/fuzz/corpus/events)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz-events-corpus)
  add_test(NAME events_fuzz_short
           COMMAND fuzz_events -seed=1 -runs=20000 -dict=${CMAKE_SOURCE_DIR}/fuzz/events.dict
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/fuzz-events-
                   ${CMAKE_CURRENT_BINARY_DIR}/fuzz-events-corpus
                   ${CMAKE_SOURCE_DIR}/fuzz/corpus/events)
endif()
