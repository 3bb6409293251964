# Alias kept for existing build scripts: the generic 64-bit ARM board is the Cortex-A53
# class of boards/rpi-zero2w (Debian multiarch libraries, tests under qemu-aarch64).
include(${CMAKE_CURRENT_LIST_DIR}/../rpi-zero2w/toolchain.cmake)
