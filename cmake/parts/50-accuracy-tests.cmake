# Tests of `voxlum accuracy`: the Pareto front and the sweep (unit), the plot writers,
# and a quick sweep of the bundled head whose CSV, SVG and PNG are checked.
if(NOT VL_CORE_ONLY AND TARGET voxlum)
  add_executable(test_accuracy ${CMAKE_SOURCE_DIR}/tests/accuracy/test_accuracy.c
                               ${CMAKE_SOURCE_DIR}/host/accuracy_pareto.c
                               ${CMAKE_SOURCE_DIR}/host/accuracy_plot.c
                               ${CMAKE_SOURCE_DIR}/host/accuracy_sweep.c)
  target_include_directories(test_accuracy PRIVATE ${CMAKE_SOURCE_DIR}/host)
  target_link_libraries(test_accuracy PRIVATE voxlum_io m)

  set(VL_ACC_DIR ${CMAKE_BINARY_DIR}/tests/accuracy)
  file(MAKE_DIRECTORY ${VL_ACC_DIR})
  add_test(NAME accuracy.pareto COMMAND test_accuracy pareto)
  add_test(NAME accuracy.sweep COMMAND test_accuracy sweep)
  add_test(NAME accuracy.plot COMMAND test_accuracy plot ${VL_ACC_DIR})

  set(scene ${CMAKE_SOURCE_DIR}/scenes/headsq.scene)
  set(small --set render.width=64 --set render.height=64)
  add_test(NAME accuracy.run_svg
           COMMAND voxlum accuracy ${scene} --quick --csv ${VL_ACC_DIR}/quick.csv
                   --plot ${VL_ACC_DIR}/quick.svg ${small})
  add_test(NAME accuracy.run_png
           COMMAND voxlum accuracy ${scene} --quick --frames 1 --plot ${VL_ACC_DIR}/quick.png ${small})
  set_tests_properties(accuracy.run_svg accuracy.run_png PROPERTIES
                       FIXTURES_SETUP vl_accuracy_run TIMEOUT 60)
  add_test(NAME accuracy.output
           COMMAND test_accuracy output ${VL_ACC_DIR}/quick.csv ${VL_ACC_DIR}/quick.svg
                   ${VL_ACC_DIR}/quick.png ${scene} render.width=64 render.height=64)
  set_tests_properties(accuracy.output PROPERTIES FIXTURES_REQUIRED vl_accuracy_run)

  # name, expected exit code, stdout regex, stderr regex, then the arguments.
  function(vl_accuracy_cli_test name rc out err)
    string(REPLACE ";" "|" args "${ARGN}")
    add_test(NAME accuracy.cli_${name}
             COMMAND ${CMAKE_COMMAND} -DVOXLUM=$<TARGET_FILE:voxlum> -DARGS=${args}
                     -DRC=${rc} -DOUT=${out} -DERR=${err}
                     -P ${CMAKE_SOURCE_DIR}/tests/image/run_cli.cmake)
  endfunction()
  set(one_line "^voxlum accuracy: [^\n]*\n$")
  vl_accuracy_cli_test(help 0 "^usage: voxlum accuracy SCENE" "^$" accuracy --help)
  vl_accuracy_cli_test(no_scene 1 "^$" "^voxlum accuracy: no scene given[^\n]*\n$" accuracy --quick)
  vl_accuracy_cli_test(bad_option 1 "^$" "^voxlum accuracy: unknown option '--frob'[^\n]*\n$"
                       accuracy ${scene} --frob)
  vl_accuracy_cli_test(two_scenes 1 "^$" "${one_line}" accuracy ${scene} ${scene})
  vl_accuracy_cli_test(bad_frames 1 "^$" "^voxlum accuracy: --frames: '0' is not 1..10000\n$"
                       accuracy ${scene} --frames 0)
  vl_accuracy_cli_test(bad_threads 1 "^$" "${one_line}" accuracy ${scene} --threads x)
  vl_accuracy_cli_test(no_value 1 "^$" "^voxlum accuracy: --csv needs a value\n$" accuracy ${scene} --csv)
  vl_accuracy_cli_test(plot_ext 1 "^$" "^voxlum accuracy: --plot: 'plot.pdf' must end in .svg or .png\n$"
                       accuracy ${scene} --plot plot.pdf)
  vl_accuracy_cli_test(missing_scene 1 "^$" "${one_line}" accuracy ${VL_ACC_DIR}/nothing.scene)
  vl_accuracy_cli_test(bad_set 1 "^$" "^voxlum accuracy: --set: \\[render\\] step[^\n]*\n$"
                       accuracy ${scene} --set render.step=0)
  vl_accuracy_cli_test(csv_unwritable 1 "rmse" "voxlum accuracy: --csv: cannot write"
                       accuracy ${scene} --quick --frames 1 ${small} --csv ${VL_ACC_DIR}/no/such/dir.csv)
endif()
