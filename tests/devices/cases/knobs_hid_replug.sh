#!/bin/sh
# Knobs, HID hot-plug: the Huion Dial 2 is unplugged and plugged back twice while
# `voxlum knobs --monitor` runs. It must keep running, say so, pick the dial up again,
# and decode every report before, between and after exactly.
CASE=knobs_hid_replug
. /lib/vl/devices.sh
modprobe uhid; modprobe hid-generic
waitfor /dev/uhid 20 || fail "no /dev/uhid"
D=/tmp/knobs_replug; mkdir -p $D
SEED=${VL_SEED:-$(cut -d' ' -f1 /proc/uptime | tr -d .)}
log "random seed $SEED"
# tests/data/hid/huion_dial2_pad_256c_0060.rdesc.hex
cat > $D/dial2.hex <<'HEX'
05 01 09 0e a1 01 85 11 05 0d 09 21 a1 02 15 00
25 01 75 01 95 01 a1 00 05 09 09 01 81 02 05 0d
09 33 81 02 95 06 81 03 a1 02 05 01 09 37 16 00
80 26 ff 7f 75 10 95 01 81 06 35 00 46 10 0e 15
00 26 10 0e 09 48 b1 02 45 00 c0 75 08 95 01 81
01 75 08 95 01 81 01 75 08 95 01 81 01 75 08 95
01 81 01 75 08 95 01 81 01 c0 c0 c0 05 01 09 06
a1 01 85 03 05 07 19 e0 29 e7 15 00 25 01 75 01
95 08 81 02 05 07 19 00 29 ff 26 ff 00 75 08 95
06 81 00 c0
HEX
dial_random() {   # dial_random N SEED
  awk -v n=$1 -v seed=$2 'BEGIN { srand(seed)
    for (i = 0; i < n; i++) {
      d = int(rand() * 61) - 30; if (d == 0) d = 1
      u = d < 0 ? d + 65536 : d
      printf "R 11 00 %02x %02x 00 00 00 00 00 | turn 0 %d\n", u % 256, int(u / 256), d
    } }'
}
{ dial_random 20 $SEED
  echo 'R 11 01 00 00 00 00 00 00 00 | press 0 0'
  echo UNPLUG                  # with the button held: no release is made up
  echo REPLUG
  echo 'R 11 00 03 00 00 00 00 00 00 | turn 0 +3'
  dial_random 20 $((SEED + 1))
  echo UNPLUG
  echo REPLUG
  dial_random 20 $((SEED + 2)); } > $D/replug.script
t0=$(cut -d' ' -f1 /proc/uptime)
vl_devtest_uhid_play --rdesc $D/dial2.hex --vid 256c --pid 0060 --script $D/replug.script -- \
  voxlum knobs --monitor --hid 256c:0060 --knob hid.rescan_ms=200 > $D/log 2>&1
rc=$?
cat $D/log
check "every report decoded, before and after each unplug" [ $rc = 0 ]
check "detached twice" [ "$(grep -c '# hid detached' $D/log)" = 2 ]
check "attached three times" [ "$(grep -c '# hid attached' $D/log)" = 3 ]
log "figures: replug run took $(awk -v a=$t0 -v b=$(cut -d' ' -f1 /proc/uptime) 'BEGIN{print b-a}') s (rescan every 200 ms)"
vl_result
