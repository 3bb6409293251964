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
