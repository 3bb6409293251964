# The fixed-point effects against the reference on the analytic scenes. They exist once
# the core has its effects (src/effects.h); before that there is nothing to compare.
if(NOT VL_CORE_ONLY AND EXISTS ${CMAKE_SOURCE_DIR}/src/effects.h)
  add_executable(test_effects_fixed ${CMAKE_SOURCE_DIR}/tests/reference/test_effects_fixed.c
                                    ${CMAKE_SOURCE_DIR}/host/reference.c)
  target_include_directories(test_effects_fixed PRIVATE ${CMAKE_SOURCE_DIR}/host)
  target_link_libraries(test_effects_fixed PRIVATE voxlum_io voxlum_core Threads::Threads m)
  foreach(t slab angle wall ramp)
    add_test(NAME reference_effects.fixed_${t} COMMAND test_effects_fixed ${t})
    set_tests_properties(reference_effects.fixed_${t} PROPERTIES LABELS "effects")
  endforeach()
endif()
