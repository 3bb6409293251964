# libFuzzer target for the MetaImage reader: cmake -DVL_FUZZ=ON -DCMAKE_C_COMPILER=clang.
# Run: fuzz_metaimage -dict=fuzz/metaimage.dict -max_len=65536 fuzz/corpus/metaimage
if(VL_FUZZ AND NOT VL_CORE_ONLY)
  # volume_file.c's dispatch names every reader, so the instrumented io library of
  # 90-fuzz-nrrd.cmake takes them all (DICOM as its built-without message).
  target_sources(voxlum_nrrd_fuzz PRIVATE ${CMAKE_SOURCE_DIR}/io/formats.c
                 ${CMAKE_SOURCE_DIR}/io/formats_open.c ${CMAKE_SOURCE_DIR}/io/nifti.c
                 ${CMAKE_SOURCE_DIR}/io/metaimage.c ${CMAKE_SOURCE_DIR}/io/orient.c
                 ${CMAKE_SOURCE_DIR}/io/rescale.c ${CMAKE_SOURCE_DIR}/io/scene_check.c)
  target_include_directories(voxlum_nrrd_fuzz PRIVATE ${NIFTI_INCLUDE_DIR})
  target_link_libraries(voxlum_nrrd_fuzz PUBLIC ${NIFTI2_LIBRARY} ${ZNZ_LIBRARY})
  add_executable(fuzz_metaimage ${CMAKE_SOURCE_DIR}/fuzz/fuzz_metaimage.c)
  target_compile_options(fuzz_metaimage PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_metaimage PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_metaimage PRIVATE voxlum_nrrd_fuzz)
endif()
