# 32-bit ARM boards of the Cortex-A7 class (VFPv4 + NEON, hard float) with Debian's armhf
# multiarch libraries; for the Cortex-A8 of the BeagleBone Black use boards/beaglebone-black.
set(VL_BOARD_TRIPLET arm-linux-gnueabihf)
set(VL_BOARD_PROCESSOR armv7l)
# 64-bit file offsets and inode numbers, as on the 64-bit boards: without them readdir()
# fails (EOVERFLOW) on file systems with 64-bit directory cookies, and volumes stop at 2 GB.
set(VL_BOARD_CFLAGS "-mcpu=cortex-a7 -mfpu=neon-vfpv4 -mfloat-abi=hard -D_FILE_OFFSET_BITS=64")
set(VL_BOARD_QEMU qemu-arm;-cpu;cortex-a7)
include(${CMAKE_CURRENT_LIST_DIR}/../debian-multiarch.cmake)
