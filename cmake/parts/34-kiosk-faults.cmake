# Each allocation failed in turn through the kiosk's start and one frame
# (tests/hostile/test_kiosk_alloc_faults.c). Only this test binary links with --wrap, so the
# allocations of voxlum's static libraries go through its counter.
if(TARGET voxlum_fw)
  add_executable(test_kiosk_alloc_faults ${CMAKE_SOURCE_DIR}/tests/hostile/test_kiosk_alloc_faults.c)
  target_link_libraries(test_kiosk_alloc_faults PRIVATE voxlum_fw)
  target_link_options(test_kiosk_alloc_faults PRIVATE
    -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=strdup,--wrap=realpath)
  add_test(NAME hostile.kiosk_alloc_faults COMMAND test_kiosk_alloc_faults)
  set_tests_properties(hostile.kiosk_alloc_faults PROPERTIES LABELS hostile TIMEOUT 120
    ENVIRONMENT "TMPDIR=${CMAKE_BINARY_DIR};ASAN_OPTIONS=detect_leaks=1")
endif()
