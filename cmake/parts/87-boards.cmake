# The shipped board files (boards/<board>/board.conf, docs/boards.md): their [knobs]
# section parses with both encoders, and the mapping it ships does something on the
# bundled head (tests/boards/board_knobs.sh: every dial moves its parameter, the camera dial
# turns the head, the buttons reach presets that exist).
set(VL_BOARDS rpi-zero2w rpi4 beaglebone-black x86-sim)
if(TARGET voxlum AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  foreach(board ${VL_BOARDS})
    add_test(NAME boards.${board}.conf
             COMMAND voxlum knobs --list --config ${CMAKE_SOURCE_DIR}/boards/${board}/board.conf)
    set_tests_properties(boards.${board}.conf PROPERTIES LABELS boards
      PASS_REGULAR_EXPRESSION "encoder 0: chip gpiochip[0-9] lines A=[0-9]+ B=[0-9]+ button=[0-9]+ full-step knob=1\nencoder 1: chip gpiochip[0-9] lines A=[0-9]+ B=[0-9]+ button=[0-9]+ full-step knob=2")
    # Under emulation the knob runs take minutes: there, only the boards of this ABI.
    if(CMAKE_CROSSCOMPILING)
      set(_abi x86_64)
      if(board MATCHES "^rpi")
        set(_abi aarch64)
      elseif(board STREQUAL "beaglebone-black")
        set(_abi arm)
      endif()
      if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^${_abi}")
        continue()
      endif()
    endif()
    add_test(NAME boards.${board}.knobs
             COMMAND sh ${CMAKE_SOURCE_DIR}/tests/boards/board_knobs.sh $<TARGET_FILE:voxlum>
                     ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/boards-tmp/${board} ${board})
    set_tests_properties(boards.${board}.knobs PROPERTIES LABELS "boards;kiosk" TIMEOUT 900)
  endforeach()
endif()
