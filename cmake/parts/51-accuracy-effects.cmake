# `voxlum accuracy` on the effects: the sweep's effect settings (unit), and a quick run of
# the shaded head whose CSV must list every gradient precision.
if(NOT VL_CORE_ONLY AND TARGET voxlum)
  add_executable(test_accuracy_effects ${CMAKE_SOURCE_DIR}/tests/accuracy/test_accuracy_effects.c
                                       ${CMAKE_SOURCE_DIR}/host/accuracy_sweep.c)
  target_include_directories(test_accuracy_effects PRIVATE ${CMAKE_SOURCE_DIR}/host)
  target_link_libraries(test_accuracy_effects PRIVATE voxlum_io m)
  add_test(NAME accuracy_effects.sweep COMMAND test_accuracy_effects)

  set(VL_ACCFX_DIR ${CMAKE_BINARY_DIR}/tests/accuracy_effects)
  file(MAKE_DIRECTORY ${VL_ACCFX_DIR})
  add_test(NAME accuracy_effects.run_shaded
           COMMAND voxlum accuracy ${CMAKE_SOURCE_DIR}/scenes/headsq-shaded.scene --quick
                   --frames 1 --csv ${VL_ACCFX_DIR}/shaded.csv --plot ${VL_ACCFX_DIR}/shaded.svg
                   --set render.width=32 --set render.height=32)
  set_tests_properties(accuracy_effects.run_shaded PROPERTIES TIMEOUT 300
                       FIXTURES_SETUP vl_accuracy_effects_run)
  add_test(NAME accuracy_effects.csv_lists_bits
           COMMAND ${CMAKE_COMMAND} -DCSV=${VL_ACCFX_DIR}/shaded.csv
                   -P ${CMAKE_SOURCE_DIR}/tests/accuracy/check_effects_csv.cmake)
  set_tests_properties(accuracy_effects.csv_lists_bits PROPERTIES
                       FIXTURES_REQUIRED vl_accuracy_effects_run)
endif()
