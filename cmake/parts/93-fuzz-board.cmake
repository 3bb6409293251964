# libFuzzer target for the board file and the --source option list (firmware/board.c over
# io/ini.c). Run: fuzz_board fuzz/corpus/board
if(VL_FUZZ AND NOT VL_CORE_ONLY)
  add_executable(fuzz_board ${CMAKE_SOURCE_DIR}/fuzz/fuzz_board.c ${CMAKE_SOURCE_DIR}/firmware/board.c
                 ${CMAKE_SOURCE_DIR}/firmware/knob_map.c ${CMAKE_SOURCE_DIR}/io/ini.c
                 ${CMAKE_SOURCE_DIR}/io/scene_check.c ${CMAKE_SOURCE_DIR}/io/err.c
                 ${CMAKE_SOURCE_DIR}/src/scene.c)
  target_include_directories(fuzz_board PRIVATE ${CMAKE_SOURCE_DIR}/firmware ${CMAKE_SOURCE_DIR}/io
                             ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(fuzz_board PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(fuzz_board PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_board PRIVATE m)
  add_test(NAME board_fuzz_seeds COMMAND fuzz_board -runs=0 ${CMAKE_SOURCE_DIR}/fuzz/corpus/board)
endif()
