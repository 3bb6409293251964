# The knob mapping under hostile configurations and event streams (tests/knobs).
if(NOT VL_CORE_ONLY AND VL_KNOBS_LIB)
  add_executable(test_knob_property ${CMAKE_SOURCE_DIR}/tests/knobs/test_knob_property.c)
  target_link_libraries(test_knob_property PRIVATE ${VL_KNOBS_LIB} voxlum_io m)
  add_test(NAME knobs_map_property COMMAND test_knob_property)
  set_tests_properties(knobs_map_property PROPERTIES LABELS hostile)
endif()
