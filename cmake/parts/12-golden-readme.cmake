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
