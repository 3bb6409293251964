#!/bin/sh
# Knobs, end to end: turns of a Huion Keydial K20 (uhid, its real pad descriptor) steer a
# render. The mouse wheel (knob 0) turns the camera 15 degrees a detent, the consumer
# volume keys (knob 1) scale the opacities by 0.25 a detent. The frame voxlum renders after
# three wheel detents and two volume-up presses must equal, byte for byte, the frame of a
# scene written with azimuth 45 and every opacity times 1.5; and differ from the start.
CASE=knobs_render
. /lib/vl/devices.sh
modprobe uhid; modprobe hid-generic
waitfor /dev/uhid 20 || fail "no /dev/uhid"
D=/tmp/knobs_render; mkdir -p $D
# tests/data/hid/huion_keydial_k20_pad_256c_0069.rdesc.hex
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
# A random 24^3 uint8 volume (written here: guest-lib's gen_volume sizes uint8 as 2 bytes).
dd if=/dev/urandom of=/tmp/kvol.raw bs=13824 count=1 2>/dev/null
printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 24 24 24\nencoding: raw\ndata file: kvol.raw\n' > /tmp/kvol.nhdr
scene() {   # scene AZIMUTH OPACITY_MID OPACITY_TOP
  printf '[volume]\nfile = /tmp/kvol.nhdr\n[transfer]\nunit = 1\npoint = 0 0 0 0 0\n'
  printf 'point = 128 1 0.5 0.25 %s\npoint = 255 1 1 1 %s\n' "$2" "$3"
  printf '[camera]\nazimuth = %s\nelevation = 30\n[render]\nwidth = 48\nheight = 48\n' "$1"
}
scene 0 0.25 0.5 > $D/start.scene
scene 45 0.375 0.75 > $D/expected.scene
cat > $D/turns.script <<'SCRIPT'
R 05 00 00 00 00 00 01 | turn 0 +1
R 05 00 00 00 00 00 01 | turn 0 +1
R 04 e9 00 | turn 1 +1
R 04 00 00
R 05 00 00 00 00 00 01 | turn 0 +1
R 04 e9 00 | turn 1 +1
R 04 00 00
SCRIPT
vl_devtest_uhid_play --rdesc $D/k20_pad.hex --vid 256c --pid 0069 --script $D/turns.script -- \
  voxlum knobs --monitor --hid 256c:0069 --count 5 --scene $D/start.scene --render $D/knobs.ppm \
    --knob knob.0=azimuth_deg --knob knob.0.step=15 \
    --knob knob.1=opacity_scale --knob knob.1.step=0.25 > $D/log 2>&1
rc=$?
cat $D/log
check "five knob events, as played" [ $rc = 0 ]
check "parameters reached: azimuth 45, opacity x1.5, two TF rebuilds" \
  grep -q 'opacity_scale=1.5 .*azimuth_deg=45 .*tf_builds=2' $D/log
voxlum render $D/expected.scene -o $D/expected.ppm || fail "rendering the expected scene"
voxlum render $D/start.scene -o $D/start.ppm || fail "rendering the start scene"
check "the knob frame equals the expected scene's, byte for byte" cmp $D/knobs.ppm $D/expected.ppm
differs() { [ -s "$1" ] && [ -s "$2" ] && ! cmp -s "$1" "$2"; }
check "and differs from the start" differs $D/knobs.ppm $D/start.ppm
vl_result
