# The double-precision reference renderer's tests: analytic answers, a brute-force
# integrator, convergence in the substep, thread independence.
if(NOT VL_CORE_ONLY)
  add_executable(test_reference ${CMAKE_SOURCE_DIR}/tests/reference/test_reference.c
                                ${CMAKE_SOURCE_DIR}/host/reference.c)
  target_include_directories(test_reference PRIVATE ${CMAKE_SOURCE_DIR}/host)
  target_link_libraries(test_reference PRIVATE voxlum_io Threads::Threads m)
  foreach(t homogeneous diagonal inside background layers brute opaque nearest convergence
            threads errors)
    add_test(NAME reference.${t} COMMAND test_reference ${t})
  endforeach()
endif()
