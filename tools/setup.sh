#!/usr/bin/env bash
# Fresh Debian 12 machine to a rendered demo: packages, build, then the bundled CT head.
# usage: setup.sh [--board BOARD]
#   --board rpi-zero2w|rpi4|beaglebone-black|x86-sim: only build for that board (its
#   CMake preset, into build/BOARD): adds the board's Debian architecture and installs its
#   cross compiler and -dev packages; the CLI's --version is run under qemu-user.
#   Without it: the desktop build, and the machine's architectures are left alone.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${VL_BUILD:-$here/build}

board=""
while [ $# -gt 0 ]; do
    case "$1" in
    --board)
        [ $# -gt 1 ] || { echo "setup.sh: --board needs a board (ls boards/)" >&2; exit 2; }
        board=$2
        shift 2
        ;;
    *) echo "setup.sh: unknown option '$1' (usage: setup.sh [--board BOARD])" >&2; exit 2 ;;
    esac
done

if [ -n "$board" ]; then
    case "$board" in
    rpi-zero2w | rpi4) arch=arm64 ;;
    beaglebone-black) arch=armhf ;;
    x86-sim) arch="" ;;
    *) echo "setup.sh: unknown board '$board' (rpi-zero2w, rpi4, beaglebone-black, x86-sim)" >&2; exit 2 ;;
    esac
    if [ -n "$arch" ]; then
        bash "$here/tools/deps.sh" --cross "$arch"
    else
        bash "$here/tools/deps.sh"
    fi
    cd "$here"
    cmake --preset "$board" >/dev/null
    cmake --build --preset "$board" -j"$(nproc)"
    # in a cross build, build/BOARD/voxlum runs the board's binary under qemu-user
    "$here/build/$board/voxlum" --version
    echo "voxlum: built for $board in $here/build/$board (cpack -G DEB there makes the package)"
    exit 0
fi

bash "$here/tools/deps.sh"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j"$(nproc)"
"$build/voxlum" render "$here/scenes/headsq.scene" -o "$here/headsq.png"
echo "voxlum: rendered $here/headsq.png"
