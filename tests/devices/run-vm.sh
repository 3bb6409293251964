#!/bin/bash
# Boots the device-test VM (qemu TCG: no KVM needed) and collects the cases' results.
#
#   run-vm.sh OUT          (OUT holds vmlinuz and initrd.cpio.gz from build-initramfs.sh)
#   env: VL_DEVICES_TIMEOUT  seconds before qemu is killed (default 900)
#        VL_DEVICES_ONLY     comma-separated case names to run (default all)
#        VL_DEVICES_MEM / VL_DEVICES_SMP   (default 1G / 2)
#        VL_DEVICES_APPEND   more NAME=value words for the guest's environment
#        VL_DEVICES_BINS     the guest programs' list (default OUT/guest-bins.txt), where
#                            the screendump checker is found
# Writes OUT/console.log and OUT/results.txt (the VL-RESULT lines).
# Exit: 0 every case passed, 1 a case failed, 2 the VM did not start or finish.
set -uo pipefail
OUT=${1:?usage: run-vm.sh OUT}
TMO=${VL_DEVICES_TIMEOUT:-900}
LOG=$OUT/console.log
RES=$OUT/results.txt
: > "$LOG"; : > "$RES"
loud() { echo "devices: ***** $* *****" >&2; }

command -v qemu-system-x86_64 >/dev/null || { loud "THE VM CANNOT START: qemu-system-x86_64 is not installed"; exit 2; }
for f in vmlinuz initrd.cpio.gz; do
  [ -s "$OUT/$f" ] || { loud "THE VM CANNOT START: $OUT/$f is missing (build-initramfs.sh)"; exit 2; }
done

# The screen (qemu -vga std: bochs-drm once the guest loads it) is read back on request:
# a case prints "VL-SCREENDUMP TAG CHECK-ARGS..." and waits on its second serial port;
# here the monitor's screendump goes to OUT/screens/TAG.ppm, vl_devtest_display_play
# checks it (check SCREEN CHECK-ARGS...) and its one-line verdict goes back to the guest.
mkdir -p "$OUT/screens"; rm -f "$OUT"/screens/*.ppm
for f in mon ctl; do rm -f "$OUT/$f.in" "$OUT/$f.out"; mkfifo "$OUT/$f.in" "$OUT/$f.out"; done
cat "$OUT/mon.out" > "$OUT/monitor.log" & mpid=$!
cat "$OUT/ctl.out" > /dev/null & cpid=$!
CHECKER=$(grep '/vl_devtest_display_play$' "${VL_DEVICES_BINS:-$OUT/guest-bins.txt}" 2>/dev/null | head -1)

# no_timer_check: under TCG on a loaded host the kernel's IO-APIC timer check can time
# out and panic ("IO-APIC + timer doesn't work"); the emulated timer is known to work.
# printk.devkmsg=on: systemd in the watchdog case logs to /dev/kmsg, which the kernel
# otherwise rate-limits (a burst of ten lines), dropping the lines the case reads.
APPEND="console=ttyS0 quiet panic=-1 vt.global_cursor_default=0 no_timer_check printk.devkmsg=on"
[ -n "${VL_DEVICES_ONLY:-}" ] && APPEND="$APPEND VL_ONLY=$VL_DEVICES_ONLY"
APPEND="$APPEND ${VL_DEVICES_APPEND:-}"
t0=$(date +%s.%N)
timeout -k 5 "$TMO" qemu-system-x86_64 \
  -m "${VL_DEVICES_MEM:-1G}" -smp "${VL_DEVICES_SMP:-2}" -accel tcg,thread=multi \
  -kernel "$OUT/vmlinuz" -initrd "$OUT/initrd.cpio.gz" -append "$APPEND" \
  -display none -vga std -serial stdio -serial "pipe:$OUT/ctl" -monitor "pipe:$OUT/mon" \
  -no-reboot \
  -device isa-debug-exit,iobase=0xf4,iosize=0x04 \
  < /dev/null > "$LOG" 2>&1 &
qpid=$!
# Show the console as it comes (CTest keeps it in the test's output).
tail -n +1 -f --pid=$qpid "$LOG" &
tpid=$!
# (every write to a FIFO under timeout: it would block for ever if qemu had just died)
# A case may send a file first (VL-FILE-BEGIN NAME, base64 lines, VL-FILE-END NAME on the
# console); an argument @NAME stands for it, as OUT/screens/NAME.
files_arg() {
  for a in "$@"; do
    case $a in
      @*) f=$OUT/screens/${a#@}
          tr -d '\r' < "$LOG" | sed -n "/^VL-FILE-BEGIN ${a#@}\$/,/^VL-FILE-END ${a#@}\$/p" |
            sed '1d;$d' | base64 -d > "$f" 2>/dev/null
          echo "$f" ;;
      *) echo "$a" ;;
    esac
  done
}
screendump() {   # screendump TAG CHECK-ARGS...: the screen to OUT/screens/TAG.ppm, checked
  tag=$1; shift
  # shellcheck disable=SC2046
  set -- $(files_arg "$@")
  shot=$OUT/screens/$tag.ppm last=-1
  timeout 5 sh -c "echo 'screendump $shot' > '$OUT/mon.in'"
  for _ in $(seq 100); do   # written once its size holds still
    size=$(stat -c %s "$shot" 2>/dev/null || echo 0)
    [ "$size" -gt 0 ] && [ "$size" = "$last" ] && break
    last=$size; sleep 0.1
  done
  if [ ! -s "$shot" ]; then verdict="FAIL no screendump"
  elif [ -z "$CHECKER" ]; then verdict="FAIL vl_devtest_display_play is not built"
  else verdict=$("$CHECKER" check "$shot" "$@" 2>&1 | head -n 1); fi
  echo "devices: screendump $tag: $verdict" >&2
  timeout 5 sh -c "echo 'VL-SCREEN $tag $verdict' > '$OUT/ctl.in'"
}
dumps=0
while kill -0 $qpid 2>/dev/null; do
  n=$(tr -d '\r' < "$LOG" | grep -c '^VL-SCREENDUMP ')
  while [ "$dumps" -lt "$n" ]; do
    dumps=$((dumps + 1))
    # shellcheck disable=SC2046
    screendump $(tr -d '\r' < "$LOG" | grep '^VL-SCREENDUMP ' | sed -n "${dumps}p" | cut -d' ' -f2-)
  done
  sleep 0.2
done
wait $qpid
qrc=$?
sleep 0.3; kill $tpid $mpid $cpid 2>/dev/null; wait $tpid $mpid $cpid 2>/dev/null
wall=$(echo "$(date +%s.%N) $t0" | awk '{printf "%.1f", $1 - $2}')

tr -d '\r' < "$LOG" | grep '^VL-RESULT ' > "$RES"
pass=$(grep -c ' PASS' "$RES"); fail=$(grep -vc ' PASS' "$RES")
echo "=============================================================="
echo "devices: qemu exit status $qrc, host wall time ${wall} s (boot and every case)"
sed 's/^/devices: /' "$RES"
status=0
case $qrc in
  1) ;;   # the guest wrote 0 failures
  124|137) loud "THE VM TIMED OUT after ${TMO} s"; status=2 ;;
  *) if [ $((qrc % 2)) = 1 ] && [ "$qrc" -gt 1 ] && [ "$qrc" -lt 256 ]; then
       echo "devices: the guest reported $(( (qrc - 1) / 2 )) failed cases"
     else
       loud "THE VM DID NOT RUN TO THE END (qemu status $qrc): see $LOG"; status=2
     fi ;;
esac
grep -q '^VL-SUMMARY' <(tr -d '\r' < "$LOG") || { [ $status = 2 ] || loud "THE VM GAVE NO SUMMARY"; status=2; }
[ "$pass" = 0 ] && [ "$fail" = 0 ] && { loud "NO CASE REPORTED A RESULT"; status=2; }
[ $status = 0 ] && [ "$fail" -gt 0 ] && status=1
echo "devices: $pass passed, $fail failed"
exit $status
