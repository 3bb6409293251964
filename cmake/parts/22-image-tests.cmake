# Tests of io/image.c (through its C API) and of `voxlum compare`.
if(NOT VL_CORE_ONLY)
  # Built from the image sources themselves, so these tests do not wait on the rest of io/.
  add_executable(vl_test_image ${CMAKE_SOURCE_DIR}/tests/image/test_image.c
                 ${CMAKE_SOURCE_DIR}/io/image.c ${CMAKE_SOURCE_DIR}/io/err.c
                 ${CMAKE_SOURCE_DIR}/io/open.c)
  target_include_directories(vl_test_image PRIVATE ${CMAKE_SOURCE_DIR}/io ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(vl_test_image PRIVATE PNG::PNG ZLIB::ZLIB m)

  set(VL_IMAGE_TEST_DIR ${CMAKE_BINARY_DIR}/tests/image)
  file(MAKE_DIRECTORY ${VL_IMAGE_TEST_DIR})
  foreach(case pfm pfm_big_endian u8 pnm16 png compare bad)
    add_test(NAME image_${case} COMMAND vl_test_image ${VL_IMAGE_TEST_DIR} ${case})
  endforeach()

  if(TARGET voxlum)
    add_test(NAME image_cli_fixtures COMMAND vl_test_image ${VL_IMAGE_TEST_DIR} fixtures)
    set_tests_properties(image_cli_fixtures PROPERTIES FIXTURES_SETUP vl_image_cli)

    # name, expected exit code, stdout regex, stderr regex, then the arguments.
    function(vl_image_cli_test name rc out err)
      string(REPLACE ";" "|" args "${ARGN}")
      add_test(NAME image_cli_${name}
               COMMAND ${CMAKE_COMMAND} -DVOXLUM=$<TARGET_FILE:voxlum> -DARGS=${args}
                       -DRC=${rc} -DOUT=${out} -DERR=${err}
                       -P ${CMAKE_SOURCE_DIR}/tests/image/run_cli.cmake)
      set_tests_properties(image_cli_${name} PROPERTIES FIXTURES_REQUIRED vl_image_cli)
    endfunction()

    set(a ${VL_IMAGE_TEST_DIR}/cli-a.pgm)
    set(b ${VL_IMAGE_TEST_DIR}/cli-b.png)
    set(c ${VL_IMAGE_TEST_DIR}/cli-c.pgm)
    # a and b: one of four pixels off by 128/255, so RMSE = 64/255 = 0.25098.
    vl_image_cli_test(same 0 "rmse 0\npsnr_db inf\nmax_abs 0\nmax_abs_255 0\nshare_over_1_255 0\n$" "^$"
                      compare ${a} ${a})
    vl_image_cli_test(differ 0 "^rmse 0.25098[0-9]*\npsnr_db 12.00[0-9]*\nmax_abs 0.50196[0-9]*\nmax_abs_255 128\nshare_over_1_255 0.25\n$" "^$"
                      compare ${a} ${b})
    vl_image_cli_test(json 0 "^{\"rmse\": 0.25098[0-9]*, \"psnr_db\": 12.00[0-9]*, \"max_abs\": 0.50196[0-9]*, \"max_abs_255\": 128, \"share_over_1_255\": 0.25}\n$" "^$"
                      compare --json ${a} ${b})
    vl_image_cli_test(json_same 0 "\"psnr_db\": null" "^$" compare ${a} ${a} --json)
    vl_image_cli_test(max_abs_fail 3 "max_abs 0.5" "max_abs 0.50196[0-9]* exceeds 0.1" compare ${a} ${b} --max-abs 0.1)
    vl_image_cli_test(max_abs_pass 0 "max_abs 0.5" "^$" compare ${a} ${b} --max-abs=0.6)
    vl_image_cli_test(min_psnr_fail 3 "psnr_db 12" "below 20" compare ${a} ${b} --min-psnr 20)
    vl_image_cli_test(min_psnr_pass 0 "psnr_db 12" "^$" compare ${a} ${b} --min-psnr 10)
    vl_image_cli_test(min_psnr_same 0 "psnr_db inf" "^$" compare ${a} ${a} --min-psnr 200)
    vl_image_cli_test(size 1 "^$" "^voxlum compare: size mismatch: .*cli-a.pgm is 2x2, .*cli-c.pgm is 3x2\n$"
                      compare ${a} ${c})
    vl_image_cli_test(missing 1 "^$" "^voxlum compare: .*nothing.pgm: cannot open the image: No such file" compare ${a} ${VL_IMAGE_TEST_DIR}/nothing.pgm)
    vl_image_cli_test(one_arg 1 "^$" "^voxlum compare: .*usage" compare ${a})
    vl_image_cli_test(bad_flag 1 "^$" "^voxlum compare: unknown option '--frob'" compare ${a} ${b} --frob)
    vl_image_cli_test(bad_number 1 "^$" "^voxlum compare: --max-abs: 'x' is not a number" compare ${a} ${b} --max-abs x)
    vl_image_cli_test(help 0 "^usage: voxlum compare A B" "^$" compare --help)
  endif()
endif()
