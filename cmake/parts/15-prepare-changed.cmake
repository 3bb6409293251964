# vl_renderer_prepare_changed: after random sequences of changes, a renderer told only what
# changed renders the same bits as a fresh renderer's full prepare.
add_executable(test_core_prepare_changed ${CMAKE_SOURCE_DIR}/tests/core/test_prepare_changed.c)
target_include_directories(test_core_prepare_changed PRIVATE ${CMAKE_SOURCE_DIR}/tests/core)
target_link_libraries(test_core_prepare_changed PRIVATE voxlum_core)
add_test(NAME core_prepare_changed COMMAND test_core_prepare_changed)
set_tests_properties(core_prepare_changed PROPERTIES LABELS "core")

# The benchmark of prepare per kind of change (bench/prepare_changed.c; not a test).
add_executable(bench_prepare_changed ${CMAKE_SOURCE_DIR}/bench/prepare_changed.c)
target_link_libraries(bench_prepare_changed PRIVATE voxlum_core)
