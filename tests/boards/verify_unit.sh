#!/bin/sh
# The kiosk's systemd unit passes `systemd-analyze verify`, in both its forms (the one
# this build installs, and the Type=notify one with the watchdog), installed with every
# file it names into a root of its own, so that a missing program or a misspelt setting
# fails.
# usage: verify_unit.sh SYSTEMD_ANALYZE BUILD_DIR WORK_DIR PREFIX
# PREFIX is the build's install prefix: the unit names its programs there.
set -eu
analyze=$1 build=$2 work=$3 prefix=$4
rm -rf "$work"
DESTDIR="$work/root" cmake --install "$build" >/dev/null
units="$work/root$prefix/lib/systemd/system"
[ -f "$units/voxlum-kiosk.service" ] || { echo "verify_unit: the unit was not installed" >&2; exit 1; }
cp "$build/packaging/check/voxlum-kiosk-notify.service" "$units/"
# verify resolves every unit and program inside the root: give it the host's system units
# (sysinit.target, ...) and the kill that ExecReload runs.
mkdir -p "$work/root/etc/systemd/system" "$work/root/bin"
for d in /lib/systemd/system /usr/lib/systemd/system; do
    [ -d "$d" ] && cp -rn "$d/." "$units/" 2>/dev/null || true
done
cp /bin/kill "$work/root/bin/kill"
status=0
for unit in voxlum-kiosk.service voxlum-kiosk-notify.service; do
    # verify checks that ExecStart's program exists and is executable: in the root.
    out=$("$analyze" verify --root="$work/root" "$units/$unit" 2>&1) || status=1
    # Warnings about the host's own units are not ours; any line naming this unit is.
    mine=$(printf '%s\n' "$out" | grep -F "$unit" || true)
    if [ -n "$mine" ]; then
        printf '%s\n' "$mine" >&2
        status=1
    fi
    [ $status = 0 ] && echo "verify_unit: $unit ok"
done
grep -q '^Type=notify$' "$units/voxlum-kiosk-notify.service" &&
    grep -q '^WatchdogSec=10s$' "$units/voxlum-kiosk-notify.service" ||
    { echo "verify_unit: the notify form has no watchdog" >&2; status=1; }
exit $status
