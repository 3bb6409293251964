# Raspberry Pi Zero 2 W: 64-bit Raspberry Pi OS or Debian arm64, Cortex-A53 at 1 GHz.
set(VL_BOARD_TRIPLET aarch64-linux-gnu)
set(VL_BOARD_PROCESSOR aarch64)
set(VL_BOARD_CFLAGS "-mcpu=cortex-a53")
set(VL_BOARD_QEMU qemu-aarch64;-cpu;cortex-a53)
include(${CMAKE_CURRENT_LIST_DIR}/../debian-multiarch.cmake)
