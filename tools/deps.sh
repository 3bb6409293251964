#!/usr/bin/env bash
# Installs the Debian 12 packages voxlum builds and tests with, if any are missing.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)

packages="build-essential cmake pkg-config zlib1g-dev libpng-dev teem-apps
clang libclang-rt-14-dev
gcc-aarch64-linux-gnu gcc-arm-linux-gnueabihf libc6-dev-arm64-cross libc6-dev-armhf-cross qemu-user
libhidapi-dev libgpiod-dev"
for list in "$here"/.ci/packages-*.txt; do
    [ -f "$list" ] && packages="$packages $(grep -v '^#' "$list" | tr '\n' ' ')"
done

missing=""
for p in $packages; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
    echo "voxlum: installing:$missing"
    if [ "$(id -u)" != 0 ]; then
        echo "voxlum: missing packages, run as root to install them:$missing" >&2
        exit 1
    fi
    apt-get update -q
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $missing
fi
