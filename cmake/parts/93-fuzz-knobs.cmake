# libFuzzer target for the knob mapping file and the mapping under knob events
# (firmware/knob_map.c). Run: fuzz_knobs -max_len=4096 fuzz/corpus/knobs
if(VL_FUZZ AND NOT VL_CORE_ONLY)
  add_library(voxlum_knobs_fuzz STATIC ${CMAKE_SOURCE_DIR}/firmware/knob_map.c ${CMAKE_SOURCE_DIR}/io/ini.c
              ${CMAKE_SOURCE_DIR}/io/scene_check.c ${CMAKE_SOURCE_DIR}/io/err.c
              ${CMAKE_SOURCE_DIR}/src/scene.c)
  target_include_directories(voxlum_knobs_fuzz PUBLIC ${CMAKE_SOURCE_DIR}/firmware
                             ${CMAKE_SOURCE_DIR}/io ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(voxlum_knobs_fuzz PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_libraries(voxlum_knobs_fuzz PUBLIC m)
  add_executable(fuzz_knobs ${CMAKE_SOURCE_DIR}/fuzz/fuzz_knobs.c)
  target_compile_options(fuzz_knobs PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_knobs PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_knobs PRIVATE voxlum_knobs_fuzz)
endif()
