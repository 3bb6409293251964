#!/usr/bin/env bash
# Installs the Debian 12 packages voxlum builds and tests with, if any are missing.
# usage: deps.sh [--cross ARCH...]
#   no option: the desktop build; the machine's dpkg architectures are left alone.
#   --cross arm64 armhf: also the cross compilers and qemu-user, the architectures added
#     (dpkg --add-architecture) and the target -dev packages of .ci/multiarch-*.txt
#     installed for each (zlib1g-dev:arm64, ...), as board builds need them.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)

cross_arches=""
while [ $# -gt 0 ]; do
    case "$1" in
    --cross)
        shift
        [ $# -gt 0 ] || { echo "deps.sh: --cross needs an architecture (arm64, armhf)" >&2; exit 2; }
        while [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; do
            case "$1" in
            arm64 | armhf) cross_arches="$cross_arches $1" ;;
            *) echo "deps.sh: unknown architecture '$1' (arm64, armhf)" >&2; exit 2 ;;
            esac
            shift
        done
        ;;
    *) echo "deps.sh: unknown option '$1' (usage: deps.sh [--cross arm64|armhf ...])" >&2; exit 2 ;;
    esac
done

packages="build-essential cmake pkg-config zlib1g-dev libpng-dev teem-apps
clang libclang-rt-14-dev
libhidapi-dev libgpiod-dev"
for list in "$here"/.ci/packages-*.txt; do
    [ -f "$list" ] && packages="$packages $(grep -v '^#' "$list" | tr '\n' ' ')"
done

# The target libraries' -dev packages, one per line, installed as <package>:<arch>.
multiarch_dev=""
for list in "$here"/.ci/multiarch-*.txt; do
    [ -f "$list" ] && multiarch_dev="$multiarch_dev $(grep -v '^#' "$list" | tr '\n' ' ')"
done
add_arches=""
for arch in $cross_arches; do
    case "$arch" in
    arm64) packages="$packages gcc-aarch64-linux-gnu libc6-dev-arm64-cross" ;;
    armhf) packages="$packages gcc-arm-linux-gnueabihf libc6-dev-armhf-cross" ;;
    esac
    packages="$packages qemu-user"
    for p in $multiarch_dev; do packages="$packages $p:$arch"; done
    dpkg --print-foreign-architectures | grep -qx "$arch" || add_arches="$add_arches $arch"
done

missing=""
for p in $packages; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing$add_arches" ]; then
    if [ "$(id -u)" != 0 ]; then
        [ -n "$add_arches" ] && echo "voxlum: architectures to add (dpkg --add-architecture):$add_arches" >&2
        echo "voxlum: missing packages, run as root to install them:$missing" >&2
        exit 1
    fi
    for arch in $add_arches; do
        echo "voxlum: adding the $arch architecture"
        dpkg --add-architecture "$arch"
    done
    echo "voxlum: installing:$missing"
    apt-get update -q
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $missing
fi
