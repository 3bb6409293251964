# The kiosk's file source replaying NIfTI and MetaImage files (tests/formats), next to the
# streaming tests of 30-firmware.cmake, whose capture library reads the volume back.
if(VL_CORE_ONLY OR NOT TARGET voxlum_capture_cmd)
  return()
endif()
add_executable(test_formats_source ${CMAKE_SOURCE_DIR}/tests/formats/test_source_formats.c)
target_include_directories(test_formats_source PRIVATE ${NIFTI_INCLUDE_DIR})
target_link_libraries(test_formats_source PRIVATE voxlum_capture_cmd)
add_test(NAME formats_source COMMAND test_formats_source ${VL_FORMATS_TEST_WORK}/source)
set_tests_properties(formats_source PROPERTIES LABELS "formats;stream")
