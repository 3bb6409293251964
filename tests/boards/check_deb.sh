#!/bin/sh
# Builds the Debian package of a build tree and checks it: its architecture, the files
# Debian expects where it expects them, and that every shared library its programs need
# belongs to a package it declares as a dependency. With --root DIR, the package and its
# dependencies (apt-get download, for the package's architecture) are unpacked into DIR
# (dpkg -x), every library the programs need is checked to be found inside DIR, and
# `voxlum --version` is run from DIR under qemu-user.
# usage: check_deb.sh BUILD_DIR DEB_ARCH [--root DIR]
set -eu
build=$1 arch=$2
root=""
[ "${3:-}" = --root ] && root=${4:?--root needs a directory}
fail() { echo "check_deb $arch: $*" >&2; exit 1; }

(cd "$build" && cpack -G DEB >/dev/null) || fail "cpack failed"
deb=$(ls "$build"/voxlum_*_"$arch".deb 2>/dev/null | head -1)
[ -f "$deb" ] || fail "no voxlum_*_$arch.deb in $build"
[ "$(dpkg-deb -f "$deb" Architecture)" = "$arch" ] || fail "Architecture is $(dpkg-deb -f "$deb" Architecture)"
depends=$(dpkg-deb -f "$deb" Depends)
contents=$(dpkg-deb -c "$deb" | awk '{print $6}')
for f in ./usr/bin/voxlum ./usr/bin/voxlum-produce ./usr/lib/systemd/system/voxlum-kiosk.service \
    ./usr/lib/udev/rules.d/60-voxlum.rules ./usr/lib/sysusers.d/voxlum.conf \
    ./etc/default/voxlum-kiosk ./usr/share/voxlum/boards/rpi-zero2w/board.conf \
    ./usr/share/voxlum/scenes/headsq.scene ./usr/share/doc/voxlum/boards.md; do
    printf '%s\n' "$contents" | grep -qx "$f" || fail "$f is not in the package"
done
dpkg-deb --ctrl-tarfile "$deb" | tar -t | grep -qx './conffiles' || fail "no conffiles"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
dpkg-deb -x "$deb" "$work/pkg"
case "$arch" in
amd64) triplet=x86_64-linux-gnu ;;
arm64) triplet=aarch64-linux-gnu ;;
armhf) triplet=arm-linux-gnueabihf ;;
*) fail "unknown architecture" ;;
esac
# Each NEEDED library of each program: the package that holds it for this architecture
# (from this machine's multiarch installation) must be among the declared dependencies.
for prog in "$work"/pkg/usr/bin/*; do
    for lib in $(readelf -d "$prog" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
        owner=""
        for dir in /usr/lib/$triplet /lib/$triplet; do
            # (with /usr merged, dpkg knows a library under one of the two paths only)
            [ -e "$dir/$lib" ] && owner=$(dpkg -S "$dir/$lib" 2>/dev/null | head -1 | cut -d: -f1)
            [ -n "$owner" ] && break
        done
        [ -n "$owner" ] || fail "$(basename "$prog") needs $lib, which no installed $arch package holds"
        printf '%s\n' "$depends" | tr ',' '\n' | sed 's/^ *//; s/ .*//' | grep -qx "$owner" ||
            fail "$(basename "$prog") needs $lib (package $owner), not in Depends: $depends"
    done
done
echo "check_deb $arch: $(basename "$deb") ok (Depends: $depends)"
[ -n "$root" ] || exit 0

# ---- a clean root of the package's architecture ----
rm -rf "$root"
mkdir -p "$root" "$work/debs"
chmod 0755 "$work" && chmod 0777 "$work/debs"   # apt-get download fetches as _apt
deps=$(printf '%s\n' "$depends" | tr ',' '\n' | sed 's/^ *//; s/ .*//')
# the dependencies' own dependencies, for this architecture
all=$(apt-cache depends --recurse --no-recommends --no-suggests --no-conflicts --no-breaks \
    --no-replaces --no-enhances $(for p in $deps; do printf '%s:%s ' "$p" "$arch"; done) 2>/dev/null |
    sed -n "s/^\([a-z0-9][a-z0-9.+-]*\):$arch\$/\1/p; s/^ *\(Pre\)\{0,1\}Depends: \([a-z0-9][a-z0-9.+-]*\):$arch\$/\2/p" | sort -u)
(cd "$work/debs" && apt-get download $(for p in $all; do printf '%s:%s ' "$p" "$arch"; done) >/dev/null) ||
    fail "apt-get download of the dependencies failed"
for d in "$work"/debs/*.deb "$deb"; do
    dpkg-deb -x "$d" "$root"
done
# Debian 12 packages still ship /lib; the programs' interpreter is /lib/ld-linux-*.
interp=$(readelf -l "$root/usr/bin/voxlum" | sed -n 's/.*interpreter: \(.*\)\]/\1/p')
[ -e "$root$interp" ] || fail "the interpreter $interp is not in the root"
# Every NEEDED of the programs and of the libraries they pull in is found in the root.
todo="$root/usr/bin/voxlum $root/usr/bin/voxlum-produce"
seen=""
while [ -n "$todo" ]; do
    set -- $todo
    f=$1
    shift
    todo="$*"
    for lib in $(readelf -d "$f" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
        case " $seen " in *" $lib "*) continue ;; esac
        seen="$seen $lib"
        found=""
        for dir in /usr/lib/$triplet /lib/$triplet /usr/lib /lib; do
            [ -e "$root$dir/$lib" ] && found="$root$dir/$lib" && break
        done
        [ -n "$found" ] || fail "$lib (needed by $(basename "$f")) is not in the root"
        todo="$todo $found"
    done
done
case "$arch" in
arm64) emu="qemu-aarch64 -L $root" ;;
armhf) emu="qemu-arm -L $root" ;;
amd64) emu="" ;;
esac
version=$($emu "$root/usr/bin/voxlum" --version) || fail "voxlum --version failed in the root"
echo "check_deb $arch: in the root $root: $version (libraries:$seen)"
