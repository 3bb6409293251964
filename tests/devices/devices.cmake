# Device tests in a VM: Debian's kernel under qemu with vivid, gpio-sim and uhid.
# One fixture test (devices.vm) builds the initramfs and boots the VM once; each case
# script in tests/devices/cases/ becomes a test that asserts its VL-RESULT line.
# Build everything first (cmake --build): CTest does not build the guest programs.
#
# Guest programs: voxlum, voxlum-produce, voxlum-kiosk and every executable target whose name starts
# with vl_devtest_ (defined in the top directory, e.g. in a cmake/parts fragment) are
# copied into the guest's /bin with their shared libraries.

add_executable(vl_devtest_exit ${CMAKE_CURRENT_LIST_DIR}/vl_devtest_exit.c)

set(VL_DEVICES_DIR ${CMAKE_BINARY_DIR}/devices)
set(VL_DEVICES_GUEST_BINS ${VL_DEVICES_DIR}/guest-bins.txt)

function(vl_devices_write_guest_bins)
  get_property(_targets DIRECTORY ${CMAKE_SOURCE_DIR} PROPERTY BUILDSYSTEM_TARGETS)
  set(_lines "")
  foreach(_t ${_targets})
    if(_t MATCHES "^vl_devtest_" OR _t MATCHES "^voxlum(-produce|-kiosk)?$")
      get_target_property(_type ${_t} TYPE)
      if(_type STREQUAL "EXECUTABLE")
        string(APPEND _lines "$<TARGET_FILE:${_t}>\n")
      endif()
    endif()
  endforeach()
  file(GENERATE OUTPUT ${VL_DEVICES_GUEST_BINS} CONTENT "${_lines}")
endfunction()
# Deferred to the end of the top directory, so fragments included later count too.
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL vl_devices_write_guest_bins)

file(GLOB VL_DEVICE_CASES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/devices/cases/*.sh)
add_test(NAME devices.vm
  COMMAND ${CMAKE_SOURCE_DIR}/tests/devices/run-devices.sh
          --src ${CMAKE_SOURCE_DIR} --out ${VL_DEVICES_DIR} --bins ${VL_DEVICES_GUEST_BINS}
          --data ${VL_SHARED_VOLUMES_DIR}
          --unit ${CMAKE_BINARY_DIR}/packaging/voxlum-kiosk.service)
set_tests_properties(devices.vm PROPERTIES FIXTURES_SETUP vl_devices_vm LABELS devices
  TIMEOUT 1500)
foreach(_case ${VL_DEVICE_CASES})
  get_filename_component(_name ${_case} NAME_WE)
  add_test(NAME devices.${_name}
    COMMAND sh ${CMAKE_SOURCE_DIR}/tests/devices/check-result.sh ${VL_DEVICES_DIR} ${_name})
  set_tests_properties(devices.${_name} PROPERTIES FIXTURES_REQUIRED vl_devices_vm
    LABELS devices)
endforeach()
