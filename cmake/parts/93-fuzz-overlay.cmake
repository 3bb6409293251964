# libFuzzer target for the overlay and the display's board-file values (firmware/overlay.c,
# firmware/display_options.c), with a seed corpus.
# cmake -DVL_FUZZ=ON -DCMAKE_C_COMPILER=clang; then: fuzz_overlay fuzz/corpus/overlay
if(VL_FUZZ AND NOT VL_CORE_ONLY)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VL_FUZZ needs clang: -DCMAKE_C_COMPILER=clang")
  endif()
  # compiled in (not linked from voxlum_fw) so that they carry the fuzzer's instrumentation
  add_executable(fuzz_overlay ${CMAKE_SOURCE_DIR}/fuzz/fuzz_overlay.c
                 ${CMAKE_SOURCE_DIR}/firmware/overlay.c ${CMAKE_SOURCE_DIR}/firmware/overlay_font.c
                 ${CMAKE_SOURCE_DIR}/firmware/display_options.c)
  target_include_directories(fuzz_overlay PRIVATE ${CMAKE_SOURCE_DIR}/firmware
                             ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(fuzz_overlay PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(fuzz_overlay PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_overlay PRIVATE voxlum_core)
  # The seeds double as a regression test: each must run clean.
  add_test(NAME overlay_fuzz_seeds
           COMMAND fuzz_overlay -runs=0 ${CMAKE_SOURCE_DIR}/fuzz/corpus/overlay)
endif()
