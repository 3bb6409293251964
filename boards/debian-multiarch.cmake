# Cross build with Debian's cross compilers against Debian's multiarch libraries: the
# board's -dev packages (zlib1g-dev:arm64, libpng-dev:armhf, ...) live in /usr/lib/<triplet>
# and /usr/include, where Debian's cross gcc already looks, so there is no find root; CMake
# is told the library architecture and pkg-config reads only the target's .pc files.
# Included by boards/<board>/toolchain.cmake after it sets VL_BOARD_TRIPLET (the GNU
# triplet), VL_BOARD_PROCESSOR (CMAKE_SYSTEM_PROCESSOR), VL_BOARD_CFLAGS (CPU flags) and
# VL_BOARD_QEMU (the qemu-user program and its -cpu, which runs the tests on a desktop).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR ${VL_BOARD_PROCESSOR})
set(CMAKE_C_COMPILER ${VL_BOARD_TRIPLET}-gcc)
set(CMAKE_C_FLAGS_INIT "${VL_BOARD_CFLAGS}")
set(CMAKE_LIBRARY_ARCHITECTURE ${VL_BOARD_TRIPLET})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${VL_BOARD_TRIPLET}/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")
# The tests run under qemu-user with the multiarch C library (libc6:<arch>, installed with
# the -dev packages), found by qemu at the usual paths: no -L. Debian's separate cross C
# library (/usr/<triplet>, libc6-<arch>-cross) is used for linking only: under qemu-user
# it cannot start a second thread (pthread_create hangs or crashes), the multiarch one can.
set(CMAKE_CROSSCOMPILING_EMULATOR ${VL_BOARD_QEMU})
