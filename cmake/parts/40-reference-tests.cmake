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
  # The subcommand on the bundled scene; a wrong output name is an error (exit 1).
  add_test(NAME reference.cli
           COMMAND voxlum reference ${CMAKE_SOURCE_DIR}/scenes/headsq.scene
                   -o ${CMAKE_BINARY_DIR}/reference_headsq.pfm
                   --set render.width=64 --set render.height=48 --substep 0.5 --threads 2)
  add_test(NAME reference.cli_help COMMAND voxlum reference --help)
  add_test(NAME reference.cli_bad_output
           COMMAND voxlum reference ${CMAKE_SOURCE_DIR}/scenes/headsq.scene -o out.png)
  set_tests_properties(reference.cli_bad_output PROPERTIES WILL_FAIL TRUE)
endif()
