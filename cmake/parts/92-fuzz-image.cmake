# libFuzzer target for the image decoders (io/image.c), with a seed corpus.
# cmake -DVL_FUZZ=ON -DCMAKE_C_COMPILER=clang; then: fuzz_image fuzz/corpus/image
if(VL_FUZZ AND NOT VL_CORE_ONLY)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VL_FUZZ needs clang: -DCMAKE_C_COMPILER=clang")
  endif()
  # The decoder sources are compiled in, not linked from voxlum_io, so that they carry the
  # fuzzer's coverage instrumentation.
  add_executable(fuzz_image ${CMAKE_SOURCE_DIR}/fuzz/fuzz_image.c
                 ${CMAKE_SOURCE_DIR}/io/image.c ${CMAKE_SOURCE_DIR}/io/err.c ${CMAKE_SOURCE_DIR}/io/open.c)
  target_include_directories(fuzz_image PRIVATE ${CMAKE_SOURCE_DIR}/io ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(fuzz_image PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(fuzz_image PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_image PRIVATE PNG::PNG ZLIB::ZLIB m)
  # The seeds double as a regression test: each must run clean.
  add_test(NAME image_fuzz_seeds
           COMMAND fuzz_image -runs=0 ${CMAKE_SOURCE_DIR}/fuzz/corpus/image)
endif()
