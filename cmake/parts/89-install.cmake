# Install rules (cmake --install: the programs, the kiosk's systemd unit, udev rules and
# system user, the board files, the scene and the docs, where Debian expects them), the
# watchdog's libsystemd, `--version`, and Debian packages (cpack -G DEB) for the build's
# architecture: amd64 natively, arm64 and armhf with a board's toolchain file.
if(VL_CORE_ONLY OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux" OR NOT TARGET voxlum)
  return()
endif()
# Debian's layout: programs in /usr/bin, configuration in /etc (GNUInstallDirs gives /etc
# for the prefix /usr), unless a prefix is asked for.
if(CMAKE_INSTALL_PREFIX_INITIALIZED_TO_DEFAULT)
  set(CMAKE_INSTALL_PREFIX /usr CACHE PATH "Install prefix" FORCE)
endif()
include(GNUInstallDirs)

# ---- version: `voxlum --version` (host/main.c) ----
target_compile_definitions(voxlum PRIVATE VL_VERSION="${PROJECT_VERSION}"
                                          VL_TARGET_ARCH="${CMAKE_SYSTEM_PROCESSOR}")

# ---- the watchdog (firmware/watchdog.c, in voxlum_fw): sd_notify through libsystemd ----
option(VL_SYSTEMD "Notify systemd (readiness, watchdog) when libsystemd is found" ON)
set(VL_HAVE_LIBSYSTEMD OFF)
if(VL_SYSTEMD AND TARGET voxlum_fw)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(VL_LIBSYSTEMD IMPORTED_TARGET libsystemd)
  if(VL_LIBSYSTEMD_FOUND)
    set(VL_HAVE_LIBSYSTEMD ON)
    set_property(SOURCE ${CMAKE_SOURCE_DIR}/firmware/watchdog.c APPEND PROPERTY
                 COMPILE_DEFINITIONS VL_HAVE_LIBSYSTEMD)
    target_link_libraries(voxlum_fw PUBLIC PkgConfig::VL_LIBSYSTEMD)
  else()
    message(STATUS "libsystemd not found: the kiosk's watchdog calls do nothing")
  endif()
endif()
if(TARGET voxlum_fw)
  add_executable(test_watchdog ${CMAKE_SOURCE_DIR}/tests/boards/test_watchdog.c
                               ${CMAKE_SOURCE_DIR}/firmware/watchdog.c)
  target_include_directories(test_watchdog PRIVATE ${CMAKE_SOURCE_DIR}/firmware)
  if(VL_HAVE_LIBSYSTEMD)
    target_link_libraries(test_watchdog PRIVATE PkgConfig::VL_LIBSYSTEMD)
  endif()
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/watchdog-tmp)
  add_test(NAME boards.watchdog COMMAND test_watchdog ${CMAKE_BINARY_DIR}/watchdog-tmp)
  set_tests_properties(boards.watchdog PROPERTIES LABELS boards)
endif()

# ---- the systemd unit ----
# Its command is voxlum-kiosk with the board file once that program is built, else the
# desktop tool's kiosk loop with the board file's [knobs]. Type=notify and the watchdog
# are on once the kiosk's loop calls vl_watchdog_ready (a service that never says READY=1
# would be killed at start).
set(VL_UNIT_EXEC_KIOSK_TOOL
    "${CMAKE_INSTALL_FULL_BINDIR}/voxlum-kiosk $VOXLUM_SCENE --board $VOXLUM_BOARD $VOXLUM_ARGS")
set(VL_UNIT_EXEC_CLI
    "${CMAKE_INSTALL_FULL_BINDIR}/voxlum kiosk $VOXLUM_SCENE --knobs $VOXLUM_BOARD --display fbdev:/dev/fb0 $VOXLUM_ARGS")
function(vl_unit_write out exec_start notify)
  set(VL_UNIT_EXEC_START "${exec_start}")
  if(notify)
    set(VL_UNIT_TYPE notify)
    set(VL_UNIT_WATCHDOG_SEC 10s)
  else()
    set(VL_UNIT_TYPE exec)
    set(VL_UNIT_WATCHDOG_SEC 0)
  endif()
  configure_file(${CMAKE_SOURCE_DIR}/packaging/voxlum-kiosk.service.in ${out} @ONLY)
endfunction()
function(vl_unit_generate)
  set(notify OFF)
  file(GLOB _loop_sources ${CMAKE_SOURCE_DIR}/firmware/*.c ${CMAKE_SOURCE_DIR}/firmware/*/*.c)
  list(FILTER _loop_sources EXCLUDE REGEX "/firmware/watchdog\\.c$")
  foreach(_f ${_loop_sources})
    file(STRINGS ${_f} _calls REGEX "vl_watchdog_ready[ ]*\\(")
    if(_calls)
      set(notify ON)
    endif()
  endforeach()
  if(TARGET voxlum-kiosk)
    vl_unit_write(${CMAKE_BINARY_DIR}/packaging/voxlum-kiosk.service "${VL_UNIT_EXEC_KIOSK_TOOL}" ${notify})
  else()
    vl_unit_write(${CMAKE_BINARY_DIR}/packaging/voxlum-kiosk.service "${VL_UNIT_EXEC_CLI}" OFF)
  endif()
  # The watchdog variant is checked by systemd-analyze too (tests/boards/verify_unit.sh).
  vl_unit_write(${CMAKE_BINARY_DIR}/packaging/check/voxlum-kiosk-notify.service
                "${VL_UNIT_EXEC_CLI}" ON)
endfunction()
# At the end of the top directory, so that voxlum-kiosk defined in any fragment counts.
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL vl_unit_generate)

find_program(VL_SYSTEMD_ANALYZE systemd-analyze)
if(VL_SYSTEMD_ANALYZE AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME boards.unit_verify
           COMMAND sh ${CMAKE_SOURCE_DIR}/tests/boards/verify_unit.sh ${VL_SYSTEMD_ANALYZE}
                   ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/unit-verify ${CMAKE_INSTALL_PREFIX})
  set_tests_properties(boards.unit_verify PROPERTIES LABELS boards)
endif()

# ---- install rules ----
# Cross builds link each CLI program as NAME.elf behind a qemu wrapper (88-cross-run.cmake):
# install the program itself.
foreach(_prog voxlum voxlum-produce)
  if(TARGET ${_prog})
    if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
      install(PROGRAMS $<TARGET_FILE:${_prog}>.elf DESTINATION ${CMAKE_INSTALL_BINDIR}
              RENAME ${_prog})
    else()
      install(TARGETS ${_prog} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    endif()
  endif()
endforeach()
# The kiosk program, once its branch of the tree is in (checked at the end of the top
# directory, as it may be defined in a later fragment).
function(vl_install_kiosk)
  if(NOT TARGET voxlum-kiosk)
    return()
  endif()
  if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
    install(PROGRAMS $<TARGET_FILE:voxlum-kiosk>.elf DESTINATION ${CMAKE_INSTALL_BINDIR}
            RENAME voxlum-kiosk)
  else()
    install(TARGETS voxlum-kiosk RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL vl_install_kiosk)

install(FILES ${CMAKE_BINARY_DIR}/packaging/voxlum-kiosk.service
        DESTINATION lib/systemd/system)
install(FILES ${CMAKE_SOURCE_DIR}/packaging/60-voxlum.rules
        DESTINATION lib/udev/rules.d)
install(FILES ${CMAKE_SOURCE_DIR}/packaging/voxlum.sysusers
        DESTINATION lib/sysusers.d RENAME voxlum.conf)
install(FILES ${CMAKE_SOURCE_DIR}/packaging/voxlum-kiosk.default
        DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/default RENAME voxlum-kiosk)
foreach(board ${VL_BOARDS})
  install(FILES ${CMAKE_SOURCE_DIR}/boards/${board}/board.conf
                ${CMAKE_SOURCE_DIR}/boards/${board}/README.md
          DESTINATION ${CMAKE_INSTALL_DATADIR}/voxlum/boards/${board})
endforeach()
install(FILES ${CMAKE_SOURCE_DIR}/scenes/headsq.scene DESTINATION ${CMAKE_INSTALL_DATADIR}/voxlum/scenes)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/scenes/data/headsq
        DESTINATION ${CMAKE_INSTALL_DATADIR}/voxlum/scenes/data)
install(FILES ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_SOURCE_DIR}/docs/boards.md
              ${CMAKE_SOURCE_DIR}/docs/kiosk.md ${CMAKE_SOURCE_DIR}/docs/knobs.md
              ${CMAKE_SOURCE_DIR}/docs/scene-format.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

# ---- Debian packages ----
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(VL_DEB_ARCH arm64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
  set(VL_DEB_ARCH armhf)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(VL_DEB_ARCH amd64)
else()
  set(VL_DEB_ARCH ${CMAKE_SYSTEM_PROCESSOR})
endif()
set(CPACK_PACKAGE_NAME voxlum)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "voxlum maintainers <voxlum@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "fixed-point volume renderer for kiosk displays")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "voxlum renders voxel volumes from files or from a V4L2 capture device, steered\nby USB dials and GPIO rotary encoders, the same bits on x86-64, armhf and arm64.\nThe package holds the voxlum tool, the kiosk's systemd unit, udev rules and\nsystem user, and the board files.")
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${VL_DEB_ARCH})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# The shared libraries the programs link (tests/boards/check_deb.sh compares them with the
# programs' NEEDED entries), at the versions of Debian 12.
set(VL_DEB_DEPENDS "libc6 (>= 2.34), zlib1g (>= 1:1.2.0), libpng16-16 (>= 1.6.2), libhidapi-hidraw0 (>= 0.10), libgpiod2 (>= 1.6)")
string(APPEND VL_DEB_DEPENDS ", libnifti2-2 (>= 3.0)")
if(VL_HAVE_LIBSYSTEMD)
  string(APPEND VL_DEB_DEPENDS ", libsystemd0")
endif()
if(VL_LIBDRM_FOUND)
  string(APPEND VL_DEB_DEPENDS ", libdrm2")
endif()
if(VL_SDL2_FOUND)
  string(APPEND VL_DEB_DEPENDS ", libsdl2-2.0-0")
endif()
if(VL_DICOM)
  string(APPEND VL_DEB_DEPENDS ", libdcmtk17, libstdc++6, libgcc-s1")
endif()
set(CPACK_DEBIAN_PACKAGE_DEPENDS "${VL_DEB_DEPENDS}")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "systemd, udev")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_SOURCE_DIR}/packaging/conffiles
                                       ${CMAKE_SOURCE_DIR}/packaging/postinst
                                       ${CMAKE_SOURCE_DIR}/packaging/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_INSTALL_DIRECTORY /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
