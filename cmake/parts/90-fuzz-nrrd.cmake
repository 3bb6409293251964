# libFuzzer target for the NRRD reader: cmake -DVL_FUZZ=ON -DCMAKE_C_COMPILER=clang.
# The reader is compiled again with coverage instrumentation, so the rest of the build
# keeps its normal flags. Run: fuzz_nrrd -max_len=65536 fuzz/corpus/nrrd
if(VL_FUZZ AND NOT VL_CORE_ONLY)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VL_FUZZ needs clang (-DCMAKE_C_COMPILER=clang)")
  endif()
  set(VL_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  add_library(voxlum_nrrd_fuzz STATIC ${CMAKE_SOURCE_DIR}/io/nrrd.c
              ${CMAKE_SOURCE_DIR}/io/volume_file.c ${CMAKE_SOURCE_DIR}/io/rawfile.c
              ${CMAKE_SOURCE_DIR}/io/err.c ${CMAKE_SOURCE_DIR}/io/open.c ${CMAKE_SOURCE_DIR}/io/pattern.c
              ${CMAKE_SOURCE_DIR}/src/types.c)
  target_include_directories(voxlum_nrrd_fuzz PUBLIC ${CMAKE_SOURCE_DIR}/io ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(voxlum_nrrd_fuzz PRIVATE ${VL_FUZZ_FLAGS})
  target_link_libraries(voxlum_nrrd_fuzz PUBLIC ZLIB::ZLIB m)
  add_executable(fuzz_nrrd ${CMAKE_SOURCE_DIR}/fuzz/fuzz_nrrd.c)
  target_compile_options(fuzz_nrrd PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_nrrd PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_nrrd PRIVATE voxlum_nrrd_fuzz)
endif()
