# libFuzzer targets for the HID report descriptor parser with reports decoded through it
# (firmware/knobs_hid_desc.c), and for capture frames through the slice path
# (firmware/slice_marker.c, slice_ring.c). The parsers are compiled in, with coverage.
# Run: fuzz_hid -max_len=2048 fuzz/corpus/hid; fuzz_slices -max_len=65536 fuzz/corpus/slices
if(VL_FUZZ AND NOT VL_CORE_ONLY)
  set(VL_FUZZ_RUN_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  add_executable(fuzz_hid ${CMAKE_SOURCE_DIR}/fuzz/fuzz_hid.c
                 ${CMAKE_SOURCE_DIR}/firmware/knobs_hid_desc.c)
  target_include_directories(fuzz_hid PRIVATE ${CMAKE_SOURCE_DIR}/firmware ${CMAKE_SOURCE_DIR}/src
                                           ${CMAKE_SOURCE_DIR}/io)
  target_compile_options(fuzz_hid PRIVATE ${VL_FUZZ_RUN_FLAGS})
  target_link_options(fuzz_hid PRIVATE -fsanitize=fuzzer,address,undefined)
  add_test(NAME hid_fuzz_seeds COMMAND fuzz_hid -runs=0 ${CMAKE_SOURCE_DIR}/fuzz/corpus/hid)
  set_tests_properties(hid_fuzz_seeds PROPERTIES LABELS hostile)

  add_executable(fuzz_slices ${CMAKE_SOURCE_DIR}/fuzz/fuzz_slices.c
                 ${CMAKE_SOURCE_DIR}/firmware/slice_marker.c ${CMAKE_SOURCE_DIR}/firmware/slice_ring.c)
  target_include_directories(fuzz_slices PRIVATE ${CMAKE_SOURCE_DIR}/firmware)
  target_compile_options(fuzz_slices PRIVATE ${VL_FUZZ_RUN_FLAGS})
  target_link_options(fuzz_slices PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_slices PRIVATE voxlum_core Threads::Threads)
  add_test(NAME slices_fuzz_seeds COMMAND fuzz_slices -runs=0 ${CMAKE_SOURCE_DIR}/fuzz/corpus/slices)
  set_tests_properties(slices_fuzz_seeds PROPERTIES LABELS hostile)
endif()
