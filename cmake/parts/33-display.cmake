# Displays (firmware/display*.c): DRM/KMS through libdrm and a desktop window through SDL2,
# each built when pkg-config finds it (a board needs no SDL2; without libdrm, `drm` is an
# error saying so), and the display and overlay unit tests (tests/display).
if(VL_CORE_ONLY OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux" OR NOT TARGET voxlum_fw)
  return()
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(VL_LIBDRM IMPORTED_TARGET libdrm)
pkg_check_modules(VL_SDL2 IMPORTED_TARGET sdl2)

get_target_property(_vl_fw_sources voxlum_fw SOURCES)
if(VL_LIBDRM_FOUND)
  target_link_libraries(voxlum_fw PUBLIC PkgConfig::VL_LIBDRM)
  target_compile_definitions(voxlum_fw PRIVATE VL_HAVE_DRM=1)
else()
  message(STATUS "libdrm not found: the drm display is left out")
  list(FILTER _vl_fw_sources EXCLUDE REGEX "/firmware/display_drm\\.c$")
endif()
if(VL_SDL2_FOUND)
  target_link_libraries(voxlum_fw PUBLIC PkgConfig::VL_SDL2)
  target_compile_definitions(voxlum_fw PRIVATE VL_HAVE_SDL2=1)
else()
  message(STATUS "SDL2 not found: the sdl display is left out")
  list(FILTER _vl_fw_sources EXCLUDE REGEX "/firmware/display_sdl\\.c$")
endif()
set_property(TARGET voxlum_fw PROPERTY SOURCES ${_vl_fw_sources})

file(GLOB VL_DISPLAY_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/display/test_*.c)
foreach(src ${VL_DISPLAY_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE voxlum_fw)
  add_test(NAME display.${name} COMMAND ${name})
  set_tests_properties(display.${name} PROPERTIES LABELS "display" SKIP_RETURN_CODE 77)
endforeach()

# Device-test helper (tests/devices/cases/display_*.sh): copied into the VM, and run on the
# host by tests/devices/run-vm.sh to check qemu's screendumps.
add_executable(vl_devtest_display_play ${CMAKE_SOURCE_DIR}/tests/devices/display/display_play.c)
target_link_libraries(vl_devtest_display_play PRIVATE voxlum_fw)

# The SDL2 window, in a virtual X server when xvfb-run is there (else it skips).
if(VL_SDL2_FOUND)
  add_executable(test_display_sdl ${CMAKE_SOURCE_DIR}/tests/display/sdl_window.c)
  target_link_libraries(test_display_sdl PRIVATE voxlum_fw)
  find_program(VL_XVFB_RUN xvfb-run)
  if(VL_XVFB_RUN)
    add_test(NAME display.sdl_window COMMAND ${VL_XVFB_RUN} -a $<TARGET_FILE:test_display_sdl>)
  else()
    add_test(NAME display.sdl_window COMMAND test_display_sdl)
  endif()
  # (no leak check: SDL2's X11 video leaves its D-Bus connection's memory to the process's
  # end, reported from inside libdbus; the SDL driver's own buffers are freed at close)
  set_tests_properties(display.sdl_window PROPERTIES LABELS "display" SKIP_RETURN_CODE 77
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()
