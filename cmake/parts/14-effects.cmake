# The effects in the core (gradient shading, single scattering): closed forms, slice
# updates, every backend's bits. Needs only libvoxlum, so it also runs cross-compiled.
add_executable(test_core_effects ${CMAKE_SOURCE_DIR}/tests/core/test_effects.c)
target_include_directories(test_core_effects PRIVATE ${CMAKE_SOURCE_DIR}/tests/core)
target_link_libraries(test_core_effects PRIVATE voxlum_core)
add_test(NAME core_effects COMMAND test_core_effects)
set_tests_properties(core_effects PROPERTIES LABELS "core;effects")
