# Volume readers (io/nrrd.c, io/rawfile.c, io/volume_file.c) and `voxlum info`.
if(NOT VL_CORE_ONLY)
  # Teem's unu writes the reference NRRD files. It is required, not optional: without it
  # the test fails and says so, so a CI without teem-apps cannot pass silently.
  find_program(TEEM_UNU NAMES teem-unu unu)
  if(NOT TEEM_UNU)
    set(TEEM_UNU "")
    message(WARNING "teem-unu not found: test io_nrrd_unu will fail (install teem-apps)")
  endif()

  set(VL_IO_TEST_WORK ${CMAKE_BINARY_DIR}/tests/io)
  file(MAKE_DIRECTORY ${VL_IO_TEST_WORK})
  set(VL_HEADSQ_DIR ${CMAKE_SOURCE_DIR}/scenes/data/headsq)
  set(VL_TEST_DATA_DIR ${CMAKE_SOURCE_DIR}/tests/data)

  foreach(t nrrd_unu nrrd_headsq nrrd_bad volume_file)
    add_executable(test_io_${t} ${CMAKE_SOURCE_DIR}/tests/io/test_${t}.c)
    target_link_libraries(test_io_${t} PRIVATE voxlum_io)
  endforeach()
  # vl_cmd_info on its own, so the test does not depend on every other subcommand linking.
  add_executable(test_io_cmd_info ${CMAKE_SOURCE_DIR}/tests/io/test_cmd_info.c
                 ${CMAKE_SOURCE_DIR}/host/cmd_info.c)
  target_include_directories(test_io_cmd_info PRIVATE ${CMAKE_SOURCE_DIR}/host)
  target_link_libraries(test_io_cmd_info PRIVATE voxlum_io)
  add_executable(test_io_fuzz_replay ${CMAKE_SOURCE_DIR}/tests/io/fuzz_replay.c
                 ${CMAKE_SOURCE_DIR}/fuzz/fuzz_nrrd.c)
  target_link_libraries(test_io_fuzz_replay PRIVATE voxlum_io)

  add_test(NAME io_nrrd_unu COMMAND test_io_nrrd_unu "${TEEM_UNU}" ${VL_IO_TEST_WORK}/unu)
  add_test(NAME io_nrrd_headsq COMMAND test_io_nrrd_headsq ${VL_HEADSQ_DIR} ${VL_IO_TEST_WORK}/headsq)
  add_test(NAME io_nrrd_bad COMMAND test_io_nrrd_bad ${VL_IO_TEST_WORK}/bad)
  add_test(NAME io_volume_file COMMAND test_io_volume_file ${VL_TEST_DATA_DIR} ${VL_IO_TEST_WORK}/volume)
  add_test(NAME io_cmd_info COMMAND test_io_cmd_info ${VL_TEST_DATA_DIR} ${VL_HEADSQ_DIR}
           ${VL_IO_TEST_WORK}/info)
  add_test(NAME io_nrrd_fuzz_corpus COMMAND test_io_fuzz_replay ${CMAKE_SOURCE_DIR}/fuzz/corpus/nrrd)
endif()
