# voxlum-kiosk, the kiosk program on its own (firmware/app/kiosk_main.c over
# firmware/kiosk_app.c), the thread pool every renderer of the program shares
# (io/pool.c), and the kiosk's tests (tests/kiosk).
if(VL_CORE_ONLY)
  return()
endif()
target_link_libraries(voxlum_io PUBLIC Threads::Threads)

add_executable(test_pool ${CMAKE_SOURCE_DIR}/tests/kiosk/test_pool.c)
target_link_libraries(test_pool PRIVATE voxlum_io)
add_test(NAME kiosk.pool COMMAND test_pool)
set_tests_properties(kiosk.pool PROPERTIES LABELS "kiosk")

if(NOT TARGET voxlum_fw)
  return()
endif()
add_executable(voxlum-kiosk ${CMAKE_SOURCE_DIR}/firmware/app/kiosk_main.c)
target_link_libraries(voxlum-kiosk PRIVATE voxlum_fw)

foreach(t board kiosk_core events)
  add_executable(test_${t} ${CMAKE_SOURCE_DIR}/tests/kiosk/test_${t}.c)
  target_link_libraries(test_${t} PRIVATE voxlum_fw m)
  add_test(NAME kiosk.${t} COMMAND test_${t} ${CMAKE_SOURCE_DIR})
  set_tests_properties(kiosk.${t} PROPERTIES LABELS "kiosk")
endforeach()

add_test(NAME kiosk.program_sim
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/kiosk/kiosk_program.sh
                 $<TARGET_FILE:voxlum-kiosk> $<TARGET_FILE:voxlum>
                 ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/kiosk-tmp/program)
set_tests_properties(kiosk.program_sim PROPERTIES LABELS "kiosk")
