# Cross builds run their tests on the desktop under qemu-user (the toolchain file's
# CMAKE_CROSSCOMPILING_EMULATOR). CTest puts the emulator in front of a test whose command
# is a target; tests that run a program through a script (the golden images, the README's
# examples, the kiosk simulation, the CLI checks) get the program's path instead. So each
# program such scripts call is linked as <name>.elf, and <name> becomes a two-line script
# that runs it under the emulator: every script works unchanged. install() takes the .elf
# (cmake/parts/89-install.cmake).
if(NOT CMAKE_CROSSCOMPILING OR NOT CMAKE_CROSSCOMPILING_EMULATOR)
  return()
endif()

set(VL_CROSS_WRAPPED voxlum voxlum-produce voxlum-kiosk)
set(VL_CROSS_WRAPPER_DIR ${CMAKE_BINARY_DIR}/cross-wrappers)

function(vl_cross_wrap_programs)
  string(REPLACE ";" " " _emulator "${CMAKE_CROSSCOMPILING_EMULATOR}")
  foreach(_t ${VL_CROSS_WRAPPED})
    if(NOT TARGET ${_t})
      continue()
    endif()
    file(GENERATE OUTPUT ${VL_CROSS_WRAPPER_DIR}/${_t}
         CONTENT "#!/bin/sh\n# ${_t} for ${CMAKE_SYSTEM_PROCESSOR}, run by qemu-user\nexec ${_emulator} \"$<TARGET_FILE:${_t}>.elf\" \"$@\"\n"
         FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                          WORLD_READ WORLD_EXECUTE)
    add_custom_command(TARGET ${_t} POST_BUILD
      COMMAND ${CMAKE_COMMAND} -E rename $<TARGET_FILE:${_t}> $<TARGET_FILE:${_t}>.elf
      COMMAND ${CMAKE_COMMAND} -E copy ${VL_CROSS_WRAPPER_DIR}/${_t} $<TARGET_FILE:${_t}>
      VERBATIM)
    # The file CTest would hand to the emulator is the script now: no emulator for it.
    set_property(TARGET ${_t} PROPERTY CROSSCOMPILING_EMULATOR "")
  endforeach()
endfunction()
# At the end of the top directory, so that programs defined in later fragments count too.
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL vl_cross_wrap_programs)

# What instruction emulation makes too slow for CI: the double-precision reference's
# brute-force integrator (reference.brute: 32 s on x86-64, not done after 25 min under
# qemu-aarch64). Labelled emulation-slow; tools/test-all.sh and the test presets leave it
# out on ARM, the desktop suite runs it.
foreach(_t reference.brute)
  if(TEST ${_t})
    set_property(TEST ${_t} APPEND PROPERTY LABELS emulation-slow)
  endif()
endforeach()
