# Knobs: HID dials and GPIO rotary encoders (firmware/knob*.c, host/cmd_knobs.c), their unit
# tests (tests/knobs) and the helpers the VM device tests run (tests/devices/cases/knobs_*).
if(NOT VL_CORE_ONLY)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(VL_HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
  pkg_check_modules(VL_GPIOD REQUIRED IMPORTED_TARGET libgpiod)

  # The knob sources live in voxlum_fw (cmake/parts/30-firmware.cmake globs firmware/*.c);
  # until that exists, they build as a library of their own.
  if(TARGET voxlum_fw)
    set(VL_KNOBS_LIB voxlum_fw)
  else()
    file(GLOB VL_KNOBS_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/firmware/knob*.c)
    add_library(voxlum_knobs STATIC ${VL_KNOBS_SOURCES})
    target_include_directories(voxlum_knobs PUBLIC ${CMAKE_SOURCE_DIR}/firmware)
    target_link_libraries(voxlum_knobs PUBLIC voxlum_io voxlum_core)
    set(VL_KNOBS_LIB voxlum_knobs)
  endif()
  target_link_libraries(${VL_KNOBS_LIB} PUBLIC PkgConfig::VL_HIDAPI PkgConfig::VL_GPIOD)
  target_include_directories(${VL_KNOBS_LIB} PUBLIC ${CMAKE_SOURCE_DIR}/firmware)

  if(TARGET voxlum)
    target_link_libraries(voxlum PRIVATE ${VL_KNOBS_LIB})
  endif()

  foreach(t knobs_hid knobs_quad knob_map)
    add_executable(test_${t} ${CMAKE_SOURCE_DIR}/tests/knobs/test_${t}.c)
    target_link_libraries(test_${t} PRIVATE ${VL_KNOBS_LIB} m)
  endforeach()
  add_test(NAME knobs_hid_desc COMMAND test_knobs_hid ${CMAKE_SOURCE_DIR}/tests/data/hid)
  add_test(NAME knobs_quad COMMAND test_knobs_quad)
  add_test(NAME knobs_map COMMAND test_knob_map)

  # Device-test helpers, copied into the VM by tests/devices (any vl_devtest_* target).
  foreach(t uhid_play gpio_play)
    if(EXISTS ${CMAKE_SOURCE_DIR}/tests/devices/knobs/${t}.c)
      add_executable(vl_devtest_${t} ${CMAKE_SOURCE_DIR}/tests/devices/knobs/${t}.c)
    endif()
  endforeach()
endif()
