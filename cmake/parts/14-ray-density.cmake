# Fewer rays than pixels (render.ray_density): cast pixels keep their bits, the others are
# the bilinear blend of them; needs only libvoxlum, so it also runs cross-compiled.
add_executable(test_core_ray_density ${CMAKE_SOURCE_DIR}/tests/core/test_ray_density.c)
target_include_directories(test_core_ray_density PRIVATE ${CMAKE_SOURCE_DIR}/tests/core)
target_link_libraries(test_core_ray_density PRIVATE voxlum_core)
add_test(NAME core_ray_density COMMAND test_core_ray_density)
set_tests_properties(core_ray_density PROPERTIES LABELS "core")
