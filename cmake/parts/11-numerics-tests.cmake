# Numerical hard cases (tests/numerics): core only, so they also run cross-compiled under
# qemu-user (VL_CORE_ONLY builds for armhf and aarch64). numerics_hashes compares the bytes
# of fixed scenes with tests/numerics/hashes.txt; regenerate that file on x86-64 with
#   <build>/test_num_hashes --write <source>/tests/numerics/hashes.txt
foreach(t opacity geometry data random hashes)
  add_executable(test_num_${t} ${CMAKE_SOURCE_DIR}/tests/numerics/test_num_${t}.c)
  target_include_directories(test_num_${t} PRIVATE ${CMAKE_SOURCE_DIR}/tests/numerics
                                                   ${CMAKE_SOURCE_DIR}/tests/core)
  target_link_libraries(test_num_${t} PRIVATE voxlum_core m)
  if(t STREQUAL "hashes")
    add_test(NAME numerics_hashes
             COMMAND test_num_hashes ${CMAKE_SOURCE_DIR}/tests/numerics/hashes.txt)
  else()
    add_test(NAME numerics_${t} COMMAND test_num_${t})
  endif()
endforeach()
set_tests_properties(numerics_opacity numerics_geometry numerics_data numerics_random
                     numerics_hashes PROPERTIES LABELS numerics TIMEOUT 600)
