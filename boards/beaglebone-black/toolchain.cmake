# BeagleBone Black: Debian armhf, AM335x Cortex-A8 at 1 GHz with NEON (VFPv3, no integer
# divide instruction: qemu runs the tests on a Cortex-A8 model, so none may slip in).
set(VL_BOARD_TRIPLET arm-linux-gnueabihf)
set(VL_BOARD_PROCESSOR armv7l)
# 64-bit file offsets and inode numbers, as on the 64-bit boards: without them readdir()
# fails (EOVERFLOW) on file systems with 64-bit directory cookies, and volumes stop at 2 GB.
set(VL_BOARD_CFLAGS "-mcpu=cortex-a8 -mfpu=neon -mfloat-abi=hard -D_FILE_OFFSET_BITS=64")
set(VL_BOARD_QEMU qemu-arm;-cpu;cortex-a8)
include(${CMAKE_CURRENT_LIST_DIR}/../debian-multiarch.cmake)
