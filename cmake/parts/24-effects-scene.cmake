# The [effects] section of scene files: keys, ranges, overrides, writing, refusals.
if(NOT VL_CORE_ONLY)
  add_executable(test_scene_effects ${CMAKE_SOURCE_DIR}/tests/scene/test_scene_effects.c)
  target_include_directories(test_scene_effects PRIVATE ${CMAKE_SOURCE_DIR}/tests/scene)
  target_link_libraries(test_scene_effects PRIVATE voxlum_io)
  add_test(NAME scene_effects COMMAND test_scene_effects)
endif()
