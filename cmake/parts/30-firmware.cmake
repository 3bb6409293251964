# Firmware: the Linux drivers behind the core's interfaces (sources, knobs), the capture
# producer, the streaming tests (tests/stream) and the device tests in a VM (tests/devices).
if(VL_CORE_ONLY OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()

file(GLOB VL_FW_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/firmware/*.c)
add_library(voxlum_fw STATIC ${VL_FW_SOURCES})
target_include_directories(voxlum_fw PUBLIC ${CMAKE_SOURCE_DIR}/firmware)
target_link_libraries(voxlum_fw PUBLIC voxlum_io voxlum_core Threads::Threads)
target_link_libraries(voxlum PRIVATE voxlum_fw)

# host/vl_produce.c is a program of its own, not a part of `voxlum` (host/*.c is globbed).
get_target_property(_vl_host_sources voxlum SOURCES)
list(FILTER _vl_host_sources EXCLUDE REGEX "/host/vl_produce\\.c$")
set_property(TARGET voxlum PROPERTY SOURCES ${_vl_host_sources})
add_executable(voxlum-produce ${CMAKE_SOURCE_DIR}/host/vl_produce.c)
target_link_libraries(voxlum-produce PRIVATE voxlum_fw)

# The capture command on its own, so the streaming tests do not need every subcommand.
add_library(voxlum_capture_cmd STATIC ${CMAKE_SOURCE_DIR}/host/cmd_capture.c
                                      ${CMAKE_SOURCE_DIR}/host/capture_out.c)
target_include_directories(voxlum_capture_cmd PUBLIC ${CMAKE_SOURCE_DIR}/host)
target_link_libraries(voxlum_capture_cmd PUBLIC voxlum_fw)

# ---- tests/stream: file source and slice inbox, on the host (no VM) ----
set(VL_HEADSQ_SLICES_DIR "${CMAKE_SOURCE_DIR}/scenes/data/headsq"
    CACHE PATH "headsq quarter.1..93 slice files (bundled copy by default)")
# Volumes for the stream and device tests, all from the repository: neghip as bundled in
# tests/data/volumes, and the bundled CT head's 93 slices concatenated into one raw file.
set(VL_SHARED_VOLUMES_DIR "${CMAKE_BINARY_DIR}/test-volumes"
    CACHE PATH "volumes for the stream and device tests (staged from the repository)")
file(MAKE_DIRECTORY ${VL_SHARED_VOLUMES_DIR})
file(COPY ${CMAKE_SOURCE_DIR}/tests/data/volumes/neghip_66x66x66_uint8.nhdr
          ${CMAKE_SOURCE_DIR}/tests/data/volumes/neghip_66x66x66_uint8.raw
     DESTINATION ${VL_SHARED_VOLUMES_DIR})
set(vl_headsq_parts "")
foreach(i RANGE 1 93)
  list(APPEND vl_headsq_parts ${VL_HEADSQ_SLICES_DIR}/quarter.${i})
endforeach()
execute_process(COMMAND cat ${vl_headsq_parts}
                OUTPUT_FILE ${VL_SHARED_VOLUMES_DIR}/headsq_64x64x93_uint16le.raw
                RESULT_VARIABLE vl_cat_rc)
if(NOT vl_cat_rc EQUAL 0)
  message(FATAL_ERROR "cannot assemble the CT head volume from ${VL_HEADSQ_SLICES_DIR}")
endif()
file(WRITE ${VL_SHARED_VOLUMES_DIR}/headsq_64x64x93_uint16le.nhdr
"NRRD0004
# the bundled CT head (scenes/data/headsq), its slices concatenated
type: unsigned short
dimension: 3
sizes: 64 64 93
spacings: 3.2 3.2 1.5
endian: little
encoding: raw
data file: headsq_64x64x93_uint16le.raw
")
file(GLOB VL_STREAM_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/stream/test_*.c)
foreach(src ${VL_STREAM_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE voxlum_capture_cmd)
  add_test(NAME stream.${name} COMMAND ${name})
  set_tests_properties(stream.${name} PROPERTIES LABELS "stream" SKIP_RETURN_CODE 77
    ENVIRONMENT "VL_HEADSQ_SLICES_DIR=${VL_HEADSQ_SLICES_DIR};VL_SHARED_VOLUMES_DIR=${VL_SHARED_VOLUMES_DIR};VL_TEST_TMP=${CMAKE_BINARY_DIR}/stream-tmp")
endforeach()

# The device VM boots Debian's x86-64 kernel with the host's programs: not in cross builds.
if(NOT CMAKE_CROSSCOMPILING)
  include(${CMAKE_SOURCE_DIR}/tests/devices/devices.cmake)
endif()
