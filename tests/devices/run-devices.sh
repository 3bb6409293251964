#!/bin/bash
# The device tests' CTest fixture: builds the VM image, boots it once, keeps the results.
#   run-devices.sh --src SRC --out OUT --bins GUEST_BINS [--data DIR]
# Any failure to build or boot the VM fails loudly: the device tests are never skipped.
set -uo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
OUT=
args=("$@")
while [ $# -gt 0 ]; do
  [ "$1" = --out ] && OUT=$2
  [ "$1" = --bins ] && export VL_DEVICES_BINS=$2   # run-vm.sh checks screendumps with one
  shift
done
[ -n "$OUT" ] || { echo "run-devices: needs --out" >&2; exit 2; }
mkdir -p "$OUT"; rm -f "$OUT/results.txt"
t0=$(date +%s)
if ! "$HERE/build-initramfs.sh" "${args[@]}"; then
  echo "devices: ***** THE VM CANNOT START: building the initramfs failed *****" >&2
  exit 2
fi
t1=$(date +%s)
"$HERE/run-vm.sh" "$OUT"
rc=$?
echo "devices: initramfs $((t1 - t0)) s, VM $(( $(date +%s) - t1 )) s"
exit $rc
