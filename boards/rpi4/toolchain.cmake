# Raspberry Pi 4 Model B: 64-bit Raspberry Pi OS or Debian arm64, Cortex-A72 at 1.5-1.8 GHz.
set(VL_BOARD_TRIPLET aarch64-linux-gnu)
set(VL_BOARD_PROCESSOR aarch64)
set(VL_BOARD_CFLAGS "-mcpu=cortex-a72")
set(VL_BOARD_QEMU qemu-aarch64;-cpu;cortex-a72)
include(${CMAKE_CURRENT_LIST_DIR}/../debian-multiarch.cmake)
