# Hostile input: extreme scenes through both renderers, and the CLI under hostile files
# (tests/hostile, label hostile).
if(NOT VL_CORE_ONLY)
  add_executable(test_extreme_scenes ${CMAKE_SOURCE_DIR}/tests/hostile/test_extreme_scenes.c
                 ${CMAKE_SOURCE_DIR}/host/reference.c)
  target_include_directories(test_extreme_scenes PRIVATE ${CMAKE_SOURCE_DIR}/host)
  target_link_libraries(test_extreme_scenes PRIVATE voxlum_io Threads::Threads m)
  add_test(NAME hostile.extreme_scenes COMMAND test_extreme_scenes 300)
  set_tests_properties(hostile.extreme_scenes PROPERTIES LABELS hostile)
endif()
if(NOT VL_CORE_ONLY)
  add_executable(test_hostile_messages ${CMAKE_SOURCE_DIR}/tests/hostile/test_messages.c)
  target_link_libraries(test_hostile_messages PRIVATE voxlum_io)
  add_test(NAME hostile.messages COMMAND test_hostile_messages)
  set_tests_properties(hostile.messages PROPERTIES LABELS hostile)
endif()
if(TARGET voxlum)
  # Under ASan the address space cannot be limited (its shadow memory is reserved up
  # front), so the memory limit applies to the unsanitized build only.
  # No memory limit under the sanitizers (their shadow memory) nor under qemu-user, which
  # reserves a 32-bit guest's whole address space up front.
  if(VL_SANITIZE OR CMAKE_CROSSCOMPILING)
    set(VL_HOSTILE_MEM_KB 0)
  else()
    set(VL_HOSTILE_MEM_KB 4000000)
  endif()
  add_test(NAME hostile.cli
           COMMAND ${CMAKE_SOURCE_DIR}/tests/hostile/run_hostile.sh $<TARGET_FILE:voxlum>
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/hostile ${VL_HOSTILE_MEM_KB})
  set_tests_properties(hostile.cli PROPERTIES LABELS hostile)
endif()
# Each core allocation failed in turn through a volume, a renderer and a frame.
add_executable(test_alloc_faults ${CMAKE_SOURCE_DIR}/tests/hostile/test_alloc_faults.c)
target_link_libraries(test_alloc_faults PRIVATE voxlum_core)
add_test(NAME hostile.alloc_faults COMMAND test_alloc_faults)
set_tests_properties(hostile.alloc_faults PROPERTIES LABELS hostile)
if(NOT VL_CORE_ONLY)
  add_executable(test_short_reads ${CMAKE_SOURCE_DIR}/tests/hostile/test_short_reads.c)
  target_link_libraries(test_short_reads PRIVATE voxlum_io)
  add_test(NAME hostile.short_reads COMMAND test_short_reads)
  set_tests_properties(hostile.short_reads PROPERTIES LABELS hostile)
endif()
