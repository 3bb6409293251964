# The kiosk loop (firmware/kiosk.c, firmware/display*.c, host/cmd_kiosk.c) and its desktop
# simulation: tests/kiosk runs `voxlum kiosk` on the host with the file display.
if(VL_CORE_ONLY OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux" OR NOT TARGET voxlum)
  return()
endif()

foreach(t kiosk_sim kiosk_bad)
  add_test(NAME kiosk.${t}
           COMMAND sh ${CMAKE_SOURCE_DIR}/tests/kiosk/${t}.sh $<TARGET_FILE:voxlum>
                   ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/kiosk-tmp/${t})
  set_tests_properties(kiosk.${t} PROPERTIES LABELS "kiosk")
endforeach()
