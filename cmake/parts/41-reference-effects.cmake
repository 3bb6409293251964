# The reference renderer's effects (shading, single scattering) against closed forms.
if(NOT VL_CORE_ONLY)
  add_executable(test_reference_effects ${CMAKE_SOURCE_DIR}/tests/reference/test_reference_effects.c
                                        ${CMAKE_SOURCE_DIR}/host/reference.c)
  target_include_directories(test_reference_effects PRIVATE ${CMAKE_SOURCE_DIR}/host)
  target_link_libraries(test_reference_effects PRIVATE voxlum_io Threads::Threads m)
  foreach(t slab phase isotropic wall gradient shaded)
    add_test(NAME reference_effects.${t} COMMAND test_reference_effects ${t})
  endforeach()
endif()
