# NIfTI (nifti_clib), MetaImage and DICOM series (DCMTK, C++, desktop only) next to NRRD:
# io/nifti.c, io/metaimage.c, io/dicom.cc, io/orient.c, `voxlum convert`, tests/formats.
if(VL_CORE_ONLY)
  return()
endif()

# nifti_clib: Debian's libnifti2-dev (also built for armhf and arm64), NIfTI-1 and -2.
find_path(NIFTI_INCLUDE_DIR nifti2_io.h PATH_SUFFIXES nifti)
# Cross builds: Debian's libnifti2-dev cannot be installed for two architectures at once,
# so they take its (architecture-independent) headers from the host's package and link
# the target's runtime libraries (libnifti2-2, libznz3: .ci/multiarch-formats.txt) by name.
find_library(NIFTI2_LIBRARY NAMES nifti2 libnifti2.so.2)
find_library(ZNZ_LIBRARY NAMES znz libznz.so.3)
if(NOT NIFTI_INCLUDE_DIR OR NOT NIFTI2_LIBRARY OR NOT ZNZ_LIBRARY)
  message(FATAL_ERROR "nifti_clib not found (install libnifti2-dev)")
endif()
target_include_directories(voxlum_io PRIVATE ${NIFTI_INCLUDE_DIR})
target_link_libraries(voxlum_io PUBLIC ${NIFTI2_LIBRARY} ${ZNZ_LIBRARY} ZLIB::ZLIB m)

set(VL_FORMATS_TEST_WORK ${CMAKE_BINARY_DIR}/tests/formats)
file(MAKE_DIRECTORY ${VL_FORMATS_TEST_WORK})
add_executable(test_formats_nifti ${CMAKE_SOURCE_DIR}/tests/formats/test_nifti.c)
target_include_directories(test_formats_nifti PRIVATE ${NIFTI_INCLUDE_DIR})
target_link_libraries(test_formats_nifti PRIVATE voxlum_io)
target_link_libraries(test_formats_nifti PRIVATE ZLIB::ZLIB)
add_test(NAME formats_nifti COMMAND test_formats_nifti ${VL_FORMATS_TEST_WORK}/nifti
         ${CMAKE_SOURCE_DIR}/tests/data/formats/fuel.nii.gz)
set_tests_properties(formats_nifti PROPERTIES LABELS "formats")

# ITK, through plastimatch, is the second implementation the readers are checked against.
# Required like teem-unu for io_nrrd_unu: without it the test fails and says so.
find_program(PLASTIMATCH NAMES plastimatch)
if(NOT PLASTIMATCH)
  set(PLASTIMATCH "")
  message(WARNING "plastimatch not found: test formats_cross will fail (install plastimatch)")
endif()
add_executable(test_formats_cross ${CMAKE_SOURCE_DIR}/tests/formats/test_cross.c)
target_include_directories(test_formats_cross PRIVATE ${NIFTI_INCLUDE_DIR})
target_link_libraries(test_formats_cross PRIVATE voxlum_io)
add_test(NAME formats_cross COMMAND test_formats_cross "${PLASTIMATCH}" ${VL_FORMATS_TEST_WORK}/cross)
set_tests_properties(formats_cross PROPERTIES LABELS "formats")

add_executable(test_formats_metaimage ${CMAKE_SOURCE_DIR}/tests/formats/test_metaimage.c)
target_link_libraries(test_formats_metaimage PRIVATE voxlum_io ZLIB::ZLIB)
add_test(NAME formats_metaimage COMMAND test_formats_metaimage ${VL_FORMATS_TEST_WORK}/metaimage)
set_tests_properties(formats_metaimage PROPERTIES LABELS "formats")

# The MetaImage fuzz target over its corpus, in every build (and so under ASan+UBSan).
add_executable(test_formats_fuzz_replay ${CMAKE_SOURCE_DIR}/tests/io/fuzz_replay.c
               ${CMAKE_SOURCE_DIR}/fuzz/fuzz_metaimage.c)
target_link_libraries(test_formats_fuzz_replay PRIVATE voxlum_io)
add_test(NAME formats_metaimage_fuzz_corpus COMMAND test_formats_fuzz_replay
         ${CMAKE_SOURCE_DIR}/fuzz/corpus/metaimage)
set_tests_properties(formats_metaimage_fuzz_corpus PROPERTIES LABELS "formats")

# `voxlum convert` on its own (with cmd_info.c for the raw options), read back by teem-unu
# (TEEM_UNU from 20-io-tests.cmake).
add_executable(test_formats_convert ${CMAKE_SOURCE_DIR}/tests/formats/test_convert.c
               ${CMAKE_SOURCE_DIR}/host/cmd_convert.c ${CMAKE_SOURCE_DIR}/host/cmd_info.c)
target_include_directories(test_formats_convert PRIVATE ${CMAKE_SOURCE_DIR}/host ${NIFTI_INCLUDE_DIR})
target_link_libraries(test_formats_convert PRIVATE voxlum_io)
add_test(NAME formats_convert COMMAND test_formats_convert "${TEEM_UNU}" ${VL_FORMATS_TEST_WORK}/convert)
set_tests_properties(formats_convert PROPERTIES LABELS "formats")

add_executable(test_formats_orientation_render ${CMAKE_SOURCE_DIR}/tests/formats/test_orientation_render.c)
target_include_directories(test_formats_orientation_render PRIVATE ${NIFTI_INCLUDE_DIR})
target_link_libraries(test_formats_orientation_render PRIVATE voxlum_io)
add_test(NAME formats_orientation_render COMMAND test_formats_orientation_render
         $<TARGET_FILE:voxlum> ${VL_FORMATS_TEST_WORK}/render)
set_tests_properties(formats_orientation_render PROPERTIES LABELS "formats")

# DICOM series through DCMTK's dcmdata (C++): a desktop feature, on by default on the host,
# off for cross builds (-DVL_DICOM=OFF), where `voxlum` says it was built without it.
if(CMAKE_CROSSCOMPILING)
  set(VL_DICOM_DEFAULT OFF)
else()
  set(VL_DICOM_DEFAULT ON)
endif()
option(VL_DICOM "DICOM series reader (DCMTK, C++; desktop tools)" ${VL_DICOM_DEFAULT})
if(VL_DICOM)
  enable_language(CXX)
  find_path(DCMTK_INCLUDE_DIR dcmtk/dcmdata/dctk.h)
  foreach(lib dcmdata oflog ofstd)
    find_library(DCMTK_${lib}_LIBRARY ${lib})
    if(NOT DCMTK_${lib}_LIBRARY)
      message(FATAL_ERROR "DCMTK's ${lib} not found (install libdcmtk-dev, or -DVL_DICOM=OFF)")
    endif()
  endforeach()
  if(NOT DCMTK_INCLUDE_DIR)
    message(FATAL_ERROR "DCMTK headers not found (install libdcmtk-dev, or -DVL_DICOM=OFF)")
  endif()
  target_sources(voxlum_io PRIVATE ${CMAKE_SOURCE_DIR}/io/dicom.cc)
  set_source_files_properties(${CMAKE_SOURCE_DIR}/io/dicom.cc PROPERTIES
                              COMPILE_OPTIONS "-std=c++17")
  target_include_directories(voxlum_io SYSTEM PRIVATE ${DCMTK_INCLUDE_DIR})
  target_compile_definitions(voxlum_io PRIVATE VL_HAVE_DICOM)
  target_link_libraries(voxlum_io PUBLIC ${DCMTK_dcmdata_LIBRARY} ${DCMTK_oflog_LIBRARY}
                        ${DCMTK_ofstd_LIBRARY})
endif()

# The DICOM tests make their series with DCMTK's own tools (dcmodify, dump2dcm) and check
# them against its dcmdump, all from Debian's dcmtk package.
if(VL_DICOM)
  find_program(DCMTK_DCMDUMP NAMES dcmdump)
  get_filename_component(DCMTK_BIN_DIR "${DCMTK_DCMDUMP}" DIRECTORY)
  if(NOT DCMTK_DCMDUMP)
    message(WARNING "dcmdump not found: test formats_dicom will fail (install dcmtk)")
    set(DCMTK_BIN_DIR /nonexistent)
  endif()
  add_executable(test_formats_dicom ${CMAKE_SOURCE_DIR}/tests/formats/test_dicom.c)
  target_link_libraries(test_formats_dicom PRIVATE voxlum_io)
  add_test(NAME formats_dicom COMMAND test_formats_dicom ${DCMTK_BIN_DIR}
           ${CMAKE_SOURCE_DIR}/tests/data/formats/CT_small.dcm
           ${CMAKE_SOURCE_DIR}/scenes/data/headsq ${VL_FORMATS_TEST_WORK}/dicom)
  set_tests_properties(formats_dicom PROPERTIES LABELS "formats")
endif()
