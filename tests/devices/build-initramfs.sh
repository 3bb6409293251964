#!/bin/bash
# Builds the device-test VM: Debian's kernel (downloaded with apt-get download, unpacked,
# never installed), gpio-sim.ko built out of tree, and an initramfs with busybox, the
# voxlum programs, the vl_devtest_* helpers, the case scripts and test data.
#
#   build-initramfs.sh --src SRC --out OUT --bins LIST [--data DIR] [--unit FILE]
#     LIST  one guest program per line (written by CMake: guest-bins.txt)
#     DIR   volumes copied to the guest's /data (optional)
#     FILE  the kiosk's systemd unit as the build generates it, for the watchdog case;
#           with it, this machine's systemd and systemctl go into the guest too
#   env: VL_DEVICES_CACHE  kernel packages and unpacked trees, kept between runs
#                          (default /var/cache/voxlum-devices, or OUT/cache if that is
#                          not writable)
#        VL_KERNEL_PKG     linux-image-<version>-amd64 (default: what linux-image-amd64
#                          depends on)
# Writes OUT/vmlinuz and OUT/initrd.cpio.gz.
set -euo pipefail

SRC= OUT= BINS= DATA= UNIT=
while [ $# -gt 0 ]; do
  case $1 in
    --src) SRC=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --bins) BINS=$2; shift 2 ;;
    --data) DATA=$2; shift 2 ;;
    --unit) UNIT=$2; shift 2 ;;
    *) echo "build-initramfs: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -n "$SRC" ] && [ -n "$OUT" ] && [ -n "$BINS" ] || { echo "build-initramfs: needs --src, --out, --bins" >&2; exit 2; }
HERE=$SRC/tests/devices
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
t_start=$(date +%s)
say() { echo "devices: $*"; }
die() { echo "devices: ERROR: $*" >&2; exit 1; }

for tool in apt-get apt-cache dpkg-deb busybox cpio gzip depmod modprobe make gcc ldd; do
  command -v $tool >/dev/null || die "missing '$tool' (install the packages in .ci/packages-devices.txt)"
done
BUSYBOX=$(command -v busybox)
file -L "$BUSYBOX" 2>/dev/null | grep -q 'statically linked' || [ -e /bin/busybox ] || die "needs busybox-static"
[ -x /bin/busybox ] && BUSYBOX=/bin/busybox

CACHE=${VL_DEVICES_CACHE:-/var/cache/voxlum-devices}
if ! mkdir -p "$CACHE" 2>/dev/null || ! [ -w "$CACHE" ]; then CACHE=$OUT/cache; mkdir -p "$CACHE"; fi
say "cache $CACHE"

# ---- kernel packages (downloaded once, then taken from the cache) ----
mkdir -p "$CACHE/debs"
resolve_kernel() {
  KPKG=${VL_KERNEL_PKG:-$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}')}
  # no package lists at all: the newest kernel already in the cache will do
  [ -n "$KPKG" ] || KPKG=$(ls "$CACHE"/debs/linux-image-*-amd64_*.deb 2>/dev/null | sed 's#.*/##; s/_.*//' | sort -V | tail -1)
  KVER=${KPKG#linux-image-}          # 6.1.0-58-amd64
  ABI=${KVER%-amd64}                 # 6.1.0-58
  SERIES=${KVER%%.0-*}               # 6.1
}
deb_of() { ls "$CACHE"/debs/"$1"_*.deb 2>/dev/null | head -1; }
fetch_kernel() {
  local ver p
  ver=$(apt-cache show "$KPKG" 2>/dev/null | awk '/^Version:/{print $2; exit}')
  [ -n "$ver" ] || return 1
  for p in "$KPKG" "linux-headers-$KVER" "linux-headers-$ABI-common" "linux-kbuild-$SERIES" "linux-source-$SERIES"; do
    [ -n "$(deb_of "$p")" ] && continue
    say "downloading $p=$ver"
    (cd "$CACHE/debs" && apt-get download -q "$p=$ver") || return 1
  done
}
resolve_kernel
have_all() { for p in "$KPKG" "linux-headers-$KVER" "linux-headers-$ABI-common" "linux-kbuild-$SERIES" "linux-source-$SERIES"; do [ -n "$(deb_of "$p")" ] || return 1; done; }
if [ -z "$KPKG" ] || ! have_all; then
  # stale or missing package lists (or a kernel the archive no longer has): update once
  if [ -z "$KPKG" ] || ! fetch_kernel; then
    say "refreshing the package lists (apt-get update)"
    apt-get update -q >/dev/null || die "apt-get update failed"
    resolve_kernel
    [ -n "$KPKG" ] || die "cannot tell which kernel to use (apt-cache depends linux-image-amd64); set VL_KERNEL_PKG"
    fetch_kernel || die "cannot download the packages of $KPKG"
  fi
fi
say "kernel $KVER"

K=$CACHE/$KVER
if [ ! -f "$K/kroot/boot/vmlinuz-$KVER" ]; then
  rm -rf "$K/kroot"; mkdir -p "$K"
  dpkg-deb -x "$(deb_of "$KPKG")" "$K/kroot"
fi
[ -f "$K/kroot/lib/modules/$KVER/modules.dep" ] || depmod -b "$K/kroot" "$KVER"
grep -qx 'CONFIG_VIDEO_VIVID=m' "$K/kroot/boot/config-$KVER" || die "kernel $KVER has no vivid module"

# ---- gpio-sim: not in Debian's config; built from linux-source against the headers ----
HDR=$K/hdr/usr/src/linux-headers-$KVER
if [ ! -f "$HDR/.vl-ready" ]; then
  rm -rf "$K/hdr"
  for p in "linux-headers-$KVER" "linux-headers-$ABI-common" "linux-kbuild-$SERIES"; do
    dpkg-deb -x "$(deb_of "$p")" "$K/hdr"
  done
  # the arch headers' Makefile includes the common ones by their installed path
  sed -i "s#^include /usr/src/#include $K/hdr/usr/src/#" "$HDR/Makefile"
  touch "$HDR/.vl-ready"
fi
GS=$K/gpio-sim
if [ ! -f "$GS/gpio-sim.ko" ]; then
  say "building gpio-sim.ko"
  rm -rf "$GS"; mkdir -p "$GS/x"
  ls=linux-source-$SERIES
  dpkg-deb --fsys-tarfile "$(deb_of "$ls")" | tar -x -C "$GS/x" "./usr/src/$ls.tar.xz"
  tar -xJf "$GS/x/usr/src/$ls.tar.xz" -C "$GS/x" \
      "$ls/drivers/gpio/gpio-sim.c" "$ls/drivers/gpio/gpiolib.h" "$ls/kernel/irq/irq_sim.c"
  cp "$GS/x/$ls/drivers/gpio/gpio-sim.c" "$GS/gpio-sim-core.c"
  cp "$GS/x/$ls/drivers/gpio/gpiolib.h" "$GS/x/$ls/kernel/irq/irq_sim.c" "$GS/"
  rm -rf "$GS/x"
  # IRQ_SIM is off in this config, so irq_sim.c goes into the module; it calls
  # irq_to_desc(), which modules cannot use: generic_handle_irq() does the same here.
  grep -q 'handle_simple_irq(irq_to_desc(' "$GS/irq_sim.c" || die "irq_sim.c changed: check the gpio-sim build"
  sed -i 's/handle_simple_irq(irq_to_desc(\([a-z_]*\)));/generic_handle_irq(\1);/' "$GS/irq_sim.c"
  printf 'obj-m := gpio-sim.o\ngpio-sim-y := gpio-sim-core.o irq_sim.o\n' > "$GS/Kbuild"
  make -s -C "$HDR" M="$GS" modules 2>&1 | grep -v 'Skipping BTF' || true
  [ -f "$GS/gpio-sim.ko" ] || die "gpio-sim.ko did not build"
fi

# ---- the guest's root ----
R=$OUT/root
rm -rf "$R"
mkdir -p "$R"/{bin,sbin,etc,proc,sys,dev,tmp,run,data,cases,lib/vl,lib/modules/$KVER}
cp "$BUSYBOX" "$R/bin/busybox"
for a in $("$R/bin/busybox" --list); do [ -e "$R/bin/$a" ] || ln -s busybox "$R/bin/$a"; done
for a in modprobe insmod rmmod lsmod; do ln -sf ../bin/busybox "$R/sbin/$a"; done

n_bins=0
while read -r b; do
  [ -n "$b" ] || continue
  [ -x "$b" ] || die "guest program $b is not built (run cmake --build first)"
  cp "$b" "$R/bin/"; n_bins=$((n_bins + 1))
done < "$BINS"
for t in v4l2-ctl gpiodetect gpioinfo gpioset gpioget gpiomon; do
  p=$(command -v $t || true); [ -n "$p" ] && cp "$p" "$R/bin/"
done
# systemd (PID 1 of a PID namespace in the watchdog case) and systemctl, from this machine
SYSTEMD=
if [ -n "$UNIT" ]; then
  [ -f "$UNIT" ] || die "the unit $UNIT is not generated (configure the build first)"
  SYSTEMD=/lib/systemd/systemd
  [ -x "$SYSTEMD" ] && command -v systemctl >/dev/null || die "needs systemd and systemctl on this machine (package systemd)"
  mkdir -p "$R/lib/systemd/system" "$R/usr/bin"
  cp "$SYSTEMD" "$R/lib/systemd/"
  cp "$(command -v systemctl)" "$R/bin/"
  cp "$UNIT" "$R/lib/systemd/system/voxlum-kiosk.service"
fi
# shared libraries of every dynamic program, at the paths the loader expects
for f in "$R"/bin/* ${SYSTEMD:+"$R$SYSTEMD"}; do
  [ -L "$f" ] && continue
  ldd "$f" 2>/dev/null | grep -o '/[^ ]*' || true
done | sort -u | while read -r lib; do
  mkdir -p "$R$(dirname "$lib")"; cp -L "$lib" "$R$lib"
done

# modules the cases load, with what they depend on
for m in vivid uhid hid-generic configfs bochs; do
  modprobe -d "$K/kroot" -S "$KVER" --show-depends "$m"
done | awk '$1 == "insmod" {print $2}' | sort -u | while read -r ko; do
  rel=${ko#*/lib/modules/$KVER/}
  mkdir -p "$R/lib/modules/$KVER/$(dirname "$rel")"; cp "$ko" "$R/lib/modules/$KVER/$rel"
done
mkdir -p "$R/lib/modules/$KVER/extra"; cp "$GS/gpio-sim.ko" "$R/lib/modules/$KVER/extra/"
cp "$K/kroot/lib/modules/$KVER"/modules.{order,builtin,builtin.modinfo} "$R/lib/modules/$KVER/" 2>/dev/null || true
depmod -b "$R" "$KVER"

cp "$HERE/init" "$R/init"; chmod +x "$R/init"
cp "$HERE/guest-lib.sh" "$R/lib/vl/devices.sh"
cp "$HERE"/cases/*.sh "$R/cases/"
if [ -n "$DATA" ] && [ -d "$DATA" ]; then
  for f in neghip_66x66x66_uint8.nhdr neghip_66x66x66_uint8.raw \
           headsq_64x64x93_uint16le.nhdr headsq_64x64x93_uint16le.raw; do
    [ -f "$DATA/$f" ] && cp "$DATA/$f" "$R/data/"
  done
fi
cp "$K/kroot/boot/vmlinuz-$KVER" "$OUT/vmlinuz"
(cd "$R" && find . | cpio -o -H newc --quiet | gzip -1) > "$OUT/initrd.cpio.gz"
say "initramfs $(du -h "$OUT/initrd.cpio.gz" | cut -f1): $n_bins programs, $(ls "$R/cases" | wc -l) cases," \
    "$(find "$R/lib/modules" -name '*.ko' | wc -l) modules; built in $(( $(date +%s) - t_start )) s"
