#!/bin/sh
# Knobs, HID: a uhid device per real descriptor (tests/data/hid) and per built-in layout
# plays reports (the samples quoted with the descriptors, then random ones) to
# `voxlum knobs --monitor`; the events it prints must be exactly the ones expected.
CASE=knobs_hid
. /lib/vl/devices.sh
modprobe uhid; modprobe hid-generic
waitfor /dev/uhid 20 || fail "no /dev/uhid"
D=/tmp/knobs_hid; mkdir -p $D
SEED=${VL_SEED:-$(cut -d' ' -f1 /proc/uptime | tr -d .)}
log "random seed $SEED (VL_SEED=$SEED on the kernel command line repeats this run)"

# The descriptors, copied from tests/data/hid/*.rdesc.hex (README.md there: sources).
cat > $D/dial2_pad.hex <<'HEX'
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
cat > $D/dial2_pen.hex <<'HEX'
05 0d 09 02 a1 01 85 0a 09 20 a1 01 09 42 09 44
09 45 09 3c 15 00 25 01 75 01 95 06 81 02 09 32
75 01 95 01 81 02 81 03 05 01 09 30 09 31 55 0d
65 33 26 ff 7f 35 00 46 00 08 75 10 95 02 81 02
05 0d 09 30 26 ff 1f 75 10 95 01 81 02 09 3d 09
3e 15 81 25 7f 75 08 95 02 81 02 c0 c0
HEX
cat > $D/vendor.hex <<'HEX'
06 00 ff 09 01 a1 01 85 08 75 58 95 01 09 01 81
02 c0
HEX
cat > $D/k20_puck.hex <<'HEX'
05 01 09 0e a1 01 85 11 05 0d 09 21 a1 02 15 00
25 01 75 01 95 01 a1 00 05 09 09 01 81 02 05 0d
09 33 81 02 95 06 81 03 a1 02 05 01 09 37 16 00
80 26 ff 7f 75 10 95 01 81 06 35 00 46 10 0e 15
00 26 10 0e 09 48 b1 02 45 00 c0 75 08 95 01 81
01 75 08 95 01 81 01 75 08 95 01 81 01 75 08 95
01 81 01 75 08 95 01 81 01 c0 c0 c0
HEX
cat > $D/k20_pad.hex <<'HEX'
05 01 09 06 a1 01 85 03 05 07 19 e0 29 e7 15 00
25 01 75 01 95 08 81 02 05 07 19 00 29 ff 26 ff
00 75 08 95 06 81 00 c0 05 0c 09 01 a1 01 85 04
05 0c 19 00 2a 80 03 15 00 26 80 03 75 10 95 01
81 00 c0 05 01 09 02 a1 01 09 01 85 05 a1 00 05
09 19 01 29 05 15 00 25 01 95 05 75 01 81 02 95
01 75 03 81 01 05 01 09 30 09 31 16 00 80 26 ff
7f 75 10 95 02 81 06 95 01 75 08 05 01 09 38 15
81 25 7f 81 06 c0 c0
HEX
cat > $D/ack05.hex <<'HEX'
05 01 09 02 a1 01 85 09 09 01 a1 00 05 09 19 01
29 03 15 00 25 01 95 03 75 01 81 02 95 05 81 01
05 01 09 30 09 31 26 ff 7f 95 02 75 10 81 02 05
0d 09 30 26 ff 07 95 01 75 10 81 02 c0 c0 05 01
09 06 a1 01 85 06 05 07 19 e0 29 e7 15 00 25 01
75 01 95 08 81 02 05 07 19 00 29 ff 26 ff 00 75
08 95 06 81 00 c0
HEX
# PowerMate and ShuttleXpress: no descriptor bytes are known; any that lays out their
# report will do, since voxlum decodes them by VID:PID.
echo '06 00 ff 09 01 a1 01 15 00 26 ff 00 75 08 95 06 09 01 81 02 c0' > $D/powermate.hex
echo '05 0c 09 01 a1 01 15 00 26 ff 00 75 08 95 05 09 01 81 02 c0' > $D/shuttle.hex

# Random dial reports for report ID 17 (int16 LE at bytes 2-3).
dial_random() {   # dial_random N SEED
  awk -v n=$1 -v seed=$2 'BEGIN { srand(seed)
    for (i = 0; i < n; i++) {
      d = int(rand() * 601) - 300; if (d == 0) d = 1
      u = d < 0 ? d + 65536 : d
      printf "R 11 00 %02x %02x 00 00 00 00 00 | turn 0 %d\n", u % 256, int(u / 256), d
    } }'
}

play() {   # play NAME VID PID BUS MATCH: NAME.hex with NAME.script
  log "--- $1 ($2:$3, bus $4, --hid $5): $(grep -c '^R' $D/$1.script) reports"
  vl_devtest_uhid_play --rdesc $D/$1.hex --vid $2 --pid $3 --bus $4 --script $D/$1.script -- \
    voxlum knobs --monitor --hid $5 --knob hid.rescan_ms=100 > $D/$1.log 2>&1
  rc=$?
  cat $D/$1.log
  check "$1: every event as expected" [ $rc = 0 ]
}

# Huion Dial 2, pad interface: the dial, its button, and pad buttons that arrive as keys.
cat > $D/dial2_pad.script <<'EOF'
R 11 00 01 00 00 00 00 00 00 | turn 0 +1
R 11 00 ff ff 00 00 00 00 00 | turn 0 -1
R 11 00 00 00 00 00 00 00 00
R 11 01 00 00 00 00 00 00 00 | press 0 0
R 11 01 05 00 00 00 00 00 00 | turn 0 +5
R 11 00 00 00 00 00 00 00 00 | release 0 0
R 11 02 00 00 00 00 00 00 00
R 03 00 00 00 00 00 00 00
R 03 00 05 00 00 00 00 00 | press 0 1
R 03 00 00 00 00 00 00 00 | release 0 1
R 03 00 08 00 00 00 00 00 | press 0 2
R 03 00 0c 00 00 00 00 00 | release 0 2; press 0 3
R 03 00 e0 16 00 00 00 00 | release 0 3; press 0 4
R 03 00 2c 00 00 00 00 00 | release 0 4; press 0 5
R 03 00 e0 e2 1d 00 00 00 | release 0 5; press 0 6
R 03 00 00 00 00 00 00 00 | release 0 6
EOF
dial_random 100 $SEED >> $D/dial2_pad.script
play dial2_pad 256c 0060 usb any

# Keydial K20, dial interface: the same report 17; by VID:PID this time.
{ echo 'R 11 01 00 00 00 00 00 00 00 | press 0 0'
  echo 'R 11 00 00 00 00 00 00 00 00 | release 0 0'
  dial_random 50 $((SEED + 1)); } > $D/k20_puck.script
play k20_puck 256c 0069 usb 256c:0069

# Keydial K20, pad interface: the mouse Wheel is the knob (int8 at byte 6); by usage.
awk -v seed=$((SEED + 2)) 'BEGIN { srand(seed)
  for (i = 0; i < 60; i++) {
    d = int(rand() * 255) - 127; if (d == 0) d = -1
    printf "R 05 00 05 00 f0 ff %02x | turn 0 %d\n", d < 0 ? d + 256 : d, d } }' > $D/k20_pad.script
cat >> $D/k20_pad.script <<'EOF'
R 05 01 00 00 00 00 00 | press 0 0
R 05 11 00 00 00 00 00 | press 0 4
R 05 00 00 00 00 00 00 | release 0 0; release 0 4
R 04 e9 00 | turn 1 +1
R 04 00 00
R 04 ea 00 | turn 1 -1
R 04 00 00
EOF
play k20_pad 256c 0069 usb usage:1:38

# XP-Pen ACK05: its wheel is LeftCtrl + Keypad Plus / Minus (a built-in key-chord rule).
awk -v seed=$((SEED + 3)) 'BEGIN { srand(seed)
  for (i = 0; i < 40; i++) {
    if (rand() < 0.5) print "R 06 01 57 00 00 00 00 00 | turn 0 +1"
    else print "R 06 01 56 00 00 00 00 00 | turn 0 -1"
    print "R 06 00 00 00 00 00 00 00" } }' > $D/ack05.script
cat >> $D/ack05.script <<'EOF'
R 06 01 12 00 00 00 00 00 | press 0 1
R 06 01 12 3e 00 00 00 00 | press 0 3
R 06 00 00 00 00 00 00 00 | release 0 1; release 0 3
EOF
play ack05 28bd 0202 usb any

# Griffin PowerMate: byte 0 bit 0 button, byte 1 int8 rotation. The kernel keeps USB
# PowerMates away from hid-generic (its ignore list), so this one is on the Bluetooth bus.
cat > $D/powermate.script <<'EOF'
R 00 01 00 00 00 00 | turn 0 +1
R 00 ff 00 00 00 00 | turn 0 -1
R 00 07 00 00 00 00 | turn 0 +7
R 01 00 00 00 00 00 | press 0 0
R 01 f9 00 00 00 00 | turn 0 -7
R 00 00 00 00 00 00 | release 0 0
EOF
play powermate 077d 0410 bt 077d:0410

# Contour ShuttleXpress: byte 1 is the jog position; it wraps between 255 and 0.
cat > $D/shuttle.script <<'EOF'
R 00 fd 00 00 00
R 00 fe 00 00 00 | turn 0 +1
R 00 ff 00 00 00 | turn 0 +1
R 00 00 00 00 00 | turn 0 +1
R 00 01 00 00 00 | turn 0 +1
R 00 00 00 00 00 | turn 0 -1
R 00 ff 00 00 00 | turn 0 -1
R 05 ff 00 00 00
R 00 ff 00 10 00 | press 0 0
R 00 ff 00 00 01 | release 0 0; press 0 4
R 00 ff 00 00 00 | release 0 4
EOF
play shuttle 0b33 0020 usb any

# Interfaces with no dial are listed but not taken as knobs.
for n in dial2_pen vendor dial2_pad; do
  vl_devtest_uhid_play --just-run --rdesc $D/$n.hex --vid 256c --pid 0060 -- voxlum knobs --list > $D/$n.list 2>&1
  cat $D/$n.list
done
check "pen interface: listed, no knobs" grep -q '256c:0060 .*knobs=0' $D/dial2_pen.list
check "vendor interface: listed, no knobs" grep -q '256c:0060 .*knobs=0' $D/vendor.list
check "pad interface: one knob, the Dial" grep -q '256c:0060 .*knobs=1 buttons=7 layout=descriptor: knob 0: Dial rel 16b at bit 16 report 17' $D/dial2_pad.list
vl_result
