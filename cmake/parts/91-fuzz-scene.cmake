# libFuzzer target for the scene parser and overrides (io/scene_file.c), with a seed corpus.
# cmake -DVL_FUZZ=ON -DCMAKE_C_COMPILER=clang; then: fuzz_scene -dict=fuzz/scene.dict fuzz/corpus/scene
if(VL_FUZZ AND NOT VL_CORE_ONLY)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VL_FUZZ needs clang: -DCMAKE_C_COMPILER=clang")
  endif()
  # The parser and what it calls are compiled in, not linked from voxlum_io, so that they
  # carry the fuzzer's coverage instrumentation.
  add_executable(fuzz_scene ${CMAKE_SOURCE_DIR}/fuzz/fuzz_scene.c
                 ${CMAKE_SOURCE_DIR}/io/scene_file.c ${CMAKE_SOURCE_DIR}/io/ini.c ${CMAKE_SOURCE_DIR}/io/err.c ${CMAKE_SOURCE_DIR}/io/open.c
                 ${CMAKE_SOURCE_DIR}/src/scene.c ${CMAKE_SOURCE_DIR}/src/types.c)
  target_include_directories(fuzz_scene PRIVATE ${CMAKE_SOURCE_DIR}/io ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(fuzz_scene PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_scene PRIVATE m)
  # The seeds double as a regression test: each must run clean. A short deterministic
  # run from them follows; the long runs happen in CI.
  add_test(NAME scene_fuzz_seeds
           COMMAND fuzz_scene -runs=0 ${CMAKE_SOURCE_DIR}/fuzz/corpus/scene)
  # New inputs go to the first corpus directory: one in the build tree, never the seeds.
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz-scene-corpus)
  add_test(NAME scene_fuzz_short
           COMMAND fuzz_scene -seed=1 -runs=20000 -dict=${CMAKE_SOURCE_DIR}/fuzz/scene.dict
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/fuzz-scene-
                   ${CMAKE_CURRENT_BINARY_DIR}/fuzz-scene-corpus
                   ${CMAKE_SOURCE_DIR}/fuzz/corpus/scene)
endif()
