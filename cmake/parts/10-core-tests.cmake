# Core unit and analytic tests: need only libvoxlum, so they also run cross-compiled.
foreach(t fixed analytic invariance shells setup cover)
  add_executable(test_core_${t} ${CMAKE_SOURCE_DIR}/tests/core/test_${t}.c)
  target_include_directories(test_core_${t} PRIVATE ${CMAKE_SOURCE_DIR}/tests/core)
  target_link_libraries(test_core_${t} PRIVATE voxlum_core)
  add_test(NAME core_${t} COMMAND test_core_${t})
endforeach()
find_package(Threads REQUIRED)
target_link_libraries(test_core_invariance PRIVATE Threads::Threads)
