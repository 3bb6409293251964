# VL_KIOSK_PNG: whether voxlum-kiosk links libpng. AUTO (default) and ON: as the desktop
# tools do; OFF: the io and firmware libraries are built a second time without it (io/image.c
# with VL_NO_PNG) for the kiosk alone, whose file: display then writes PPM and refuses a
# .png pattern by name. Late among the fragments, so the copies take every source, option
# and library the earlier fragments gave the originals. Test: kiosk.nopng.
set(VL_KIOSK_PNG AUTO CACHE STRING "voxlum-kiosk with libpng: AUTO, ON or OFF")
set_property(CACHE VL_KIOSK_PNG PROPERTY STRINGS AUTO ON OFF)
if(NOT VL_KIOSK_PNG MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "VL_KIOSK_PNG is '${VL_KIOSK_PNG}': expected AUTO, ON or OFF")
endif()
if(NOT VL_KIOSK_PNG STREQUAL "OFF" OR NOT TARGET voxlum-kiosk)
  return()
endif()

# clone(NEW OLD DROP SWAP_FROM SWAP_TO): a static library NEW with OLD's sources, options
# and libraries, less the library DROP, with SWAP_FROM linked as SWAP_TO.
function(vl_clone_library new old drop swap_from swap_to)
  get_target_property(sources ${old} SOURCES)
  add_library(${new} STATIC ${sources})
  foreach(p INCLUDE_DIRECTORIES COMPILE_DEFINITIONS COMPILE_OPTIONS INTERFACE_INCLUDE_DIRECTORIES
            INTERFACE_COMPILE_DEFINITIONS)
    get_target_property(v ${old} ${p})
    if(v)
      set_property(TARGET ${new} PROPERTY ${p} ${v})
    endif()
  endforeach()
  foreach(p LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(v ${old} ${p})
    if(v)
      list(REMOVE_ITEM v ${drop})
      list(TRANSFORM v REPLACE "^${swap_from}$" ${swap_to})
      set_property(TARGET ${new} PROPERTY ${p} ${v})
    endif()
  endforeach()
endfunction()

vl_clone_library(voxlum_io_nopng voxlum_io PNG::PNG "-" "-")
target_compile_definitions(voxlum_io_nopng PRIVATE VL_NO_PNG)
vl_clone_library(voxlum_fw_nopng voxlum_fw PNG::PNG voxlum_io voxlum_io_nopng)
set_property(TARGET voxlum-kiosk PROPERTY LINK_LIBRARIES voxlum_fw_nopng)

add_test(NAME kiosk.nopng
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/kiosk/kiosk_nopng.sh $<TARGET_FILE:voxlum-kiosk>
                 $<TARGET_FILE:voxlum> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/kiosk-tmp/nopng)
set_tests_properties(kiosk.nopng PROPERTIES LABELS "kiosk")
