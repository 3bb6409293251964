# Golden images of the bundled CT head against the reference, and the README's examples.
if(TARGET voxlum)
  add_test(NAME golden_headsq
           COMMAND ${CMAKE_SOURCE_DIR}/tests/golden/check_golden.sh $<TARGET_FILE:voxlum>
                   ${CMAKE_SOURCE_DIR}/scenes/headsq.scene ${CMAKE_SOURCE_DIR}/tests/golden/headsq.png
                   ${CMAKE_BINARY_DIR}/golden)
  add_test(NAME readme_examples
           COMMAND ${CMAKE_SOURCE_DIR}/tests/readme/run_examples.sh ${CMAKE_SOURCE_DIR}
                   $<TARGET_FILE_DIR:voxlum> ${CMAKE_BINARY_DIR}/readme)
endif()
# The example board configurations parse (voxlum knobs --list reads them and lists their
# encoders; a malformed key fails with its line number).
if(TARGET voxlum)
  foreach(board generic-aarch64 generic-armhf)
    add_test(NAME board_config_${board}
             COMMAND $<TARGET_FILE:voxlum> knobs --list --config ${CMAKE_SOURCE_DIR}/boards/${board}/board.knobs)
    set_tests_properties(board_config_${board} PROPERTIES PASS_REGULAR_EXPRESSION "encoder 0: chip gpiochip0 lines A=17 B=27 button=22")
  endforeach()
endif()
