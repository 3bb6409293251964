#!/bin/sh
# The kiosk on bad input: what it cannot start with is one line on stderr and a non-zero
# exit; what fails while running (a source that ends, knob devices that are absent) is
# logged once and the kiosk renders on and exits 0 at --frames.
# usage: kiosk_bad.sh VOXLUM SOURCE_DIR TMP_DIR
set -u
VOXLUM=$1 SRC=$2 D=$3
rm -rf "$D"; mkdir -p "$D" || exit 1
cd "$SRC" || exit 1
fails=0
check() { what=$1; shift; if "$@"; then echo "ok   $what"; else echo "FAIL $what"; fails=$((fails + 1)); fi; }
SRC_OK=file:scenes/data/headsq/quarter.nhdr@1000
# refuses ARGS...: non-zero exit, exactly one line on stderr, nothing written
refuses() {
    "$VOXLUM" kiosk scenes/headsq.scene --frames 2 "$@" > "$D/out" 2> "$D/err"
    rc=$?
    sed 's/^/     stderr: /' "$D/err"
    [ $rc != 0 ] && [ "$(wc -l < "$D/err")" = 1 ] && [ ! -s "$D/out" ]
}
check "unknown display spec" refuses --display hdmi:0 --source $SRC_OK
check "display file that cannot be written" refuses --display file:/nonexistent/dir/f.png --source $SRC_OK
check "display pattern with two numbers" refuses --display "file:$D/f%d-%d.png" --source $SRC_OK
check "missing fbdev device" refuses --display fbdev:/dev/fb-none --source $SRC_OK
check "missing source file" refuses --display "file:$D/f.png" --source file:/nonexistent/vol.nhdr
check "unknown source kind" refuses --display "file:$D/f.png" --source tape:/dev/st0
check "missing V4L2 device" refuses --display "file:$D/f.png" --source v4l2:/dev/video-none
check "bad source rate" refuses --display "file:$D/f.png" --source file:scenes/data/headsq/quarter.nhdr@fast
printf '0 0 +1\n10 knob zero\n' > "$D/bad.events"
check "bad event line" refuses --display "file:$D/f.png" --source $SRC_OK --events "$D/bad.events"
printf '20 0 1\n10 0 1\n' > "$D/back.events"
check "events going back in time" refuses --display "file:$D/f.png" --source $SRC_OK --events "$D/back.events"
check "missing knobs file" refuses --display "file:$D/f.png" --source $SRC_OK --knobs /nonexistent.conf

# Running on: the source ends after 93 slices, the HID dial and the GPIO chip named are
# absent. Each is logged once; every period still renders (--always) and the exit is 0.
"$VOXLUM" kiosk scenes/headsq.scene --display "file:$D/run.png" --source $SRC_OK \
    --knob hid.0=1234:5678 --knob encoder.0.chip=vl-no-such-chip --knob knob.0=opacity_scale \
    --always --frames 12 --fps 10 --clock virtual --set render.width=64 --set render.height=64 \
    > "$D/run.log" 2> "$D/run.err"
rc=$?
cat "$D/run.log"; sed 's/^/     stderr: /' "$D/run.err"
check "runs on to --frames and exits 0" [ $rc = 0 ]
check "renders every period" grep -q 'frames=12 frames_skipped=0 ' "$D/run.log"
check "the whole volume arrived" grep -q 'received=93 committed=93 dropped=0' "$D/run.log"
check "the source's end logged once" [ "$(grep -c 'last slice' "$D/run.err")" = 1 ]
check "the absent GPIO chip logged once" [ "$(grep -c 'vl-no-such-chip' "$D/run.err")" = 1 ]
check "the absent HID dial logged once" [ "$(grep -ci 'hid' "$D/run.err")" = 1 ]
check "the last frame was written" [ -s "$D/run.png" ]
echo "$fails failure(s)"
[ $fails = 0 ]
