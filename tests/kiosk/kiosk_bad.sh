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
check "bad source rate" refuses --display "file:$D/f.png" --source file:scenes/data/headsq/quarter.nhdr@fast
printf '0 0 +1\n10 knob zero\n' > "$D/bad.events"
printf '0 0 1\n10 0 2147483648\n' > "$D/big.events"
check "event delta outside int" refuses --display "file:$D/f.png" --source $SRC_OK --events "$D/big.events"
mkfifo "$D/fifo.events"
check "events from a FIFO" refuses --display "file:$D/f.png" --source $SRC_OK --events "$D/fifo.events"
check "events from a directory" refuses --display "file:$D/f.png" --source $SRC_OK --events "$D"
printf '[display]\nfit = stretch\n' > "$D/bad.board"
check "bad board file" refuses --display "file:$D/f.png" --source $SRC_OK --board "$D/bad.board"
check "missing board file" refuses --display "file:$D/f.png" --source $SRC_OK --board /nonexistent.conf
check "bad budget" refuses --display "file:$D/f.png" --source $SRC_OK --budget 0
check "unwritable log" refuses --display "file:$D/f.png" --source $SRC_OK --log /nonexistent/dir/k.csv
check "bad event line" refuses --display "file:$D/f.png" --source $SRC_OK --events "$D/bad.events"
printf '20 0 1\n10 0 1\n' > "$D/back.events"
check "events going back in time" refuses --display "file:$D/f.png" --source $SRC_OK --events "$D/back.events"
check "missing knobs file" refuses --display "file:$D/f.png" --source $SRC_OK --knobs /nonexistent.conf

# Running on: the source ends after 93 slices, the HID dial and the GPIO chip named are
# absent. Each is logged once; the simulation renders on until nothing more can happen
# and the exit is 0.
"$VOXLUM" kiosk scenes/headsq.scene --display "file:$D/run.png" --source $SRC_OK \
    --knob hid.0=1234:5678 --knob encoder.0.chip=vl-no-such-chip --knob knob.0=opacity_scale \
    --clock virtual --set render.width=64 --set render.height=64 \
    > "$D/run.log" 2> "$D/run.err"
rc=$?
cat "$D/run.log"; sed 's/^/     stderr: /' "$D/run.err"
check "runs on to the end and exits 0" [ $rc = 0 ]
check "renders frames as the slices arrive" grep -q 'frames=[1-9]' "$D/run.log"
check "the whole volume arrived" grep -q 'received=93 committed=93 dropped=0' "$D/run.log"
check "the source's end logged once" [ "$(grep -c 'last slice' "$D/run.err")" = 1 ]
check "the absent GPIO chip logged once" [ "$(grep -c 'vl-no-such-chip' "$D/run.err")" = 1 ]
check "the absent HID dial logged once" [ "$(grep -ci 'hid' "$D/run.err")" = 1 ]
check "the last frame was written" [ -s "$D/run.png" ]
# A capture device absent at start is waited for, not fatal: the kiosk runs (and shows
# the last picture it has) until stopped, saying once that it waits.
"$VOXLUM" kiosk scenes/headsq.scene --display "file:$D/wait.png" --source v4l2:/dev/video-none \
    --seconds 1.5 --set render.width=32 --set render.height=32 > "$D/wait.log" 2> "$D/wait.err"
rc=$?
sed 's/^/     stderr: /' "$D/wait.err"
check "an absent V4L2 device is waited for, exit 0 at --seconds" [ $rc = 0 ]
check "the wait is said once" [ "$(grep -c 'video-none.*waiting for it' "$D/wait.err")" = 1 ]
check "a frame was shown meanwhile" [ -s "$D/wait.png" ]
# Lifecycle on the real clock: SIGHUP reloads the scene keeping the volume, SIGTERM ends
# the run cleanly (counters printed, the last frame written, exit 0).
# (The signals are sent once a frame is out: a signal the test runner leaves ignored is
# discarded if it comes before the program has set it up.)
mkdir -p "$D/life"
"$VOXLUM" kiosk scenes/headsq.scene --display "file:$D/life/f-%06d.png" \
    --source file:scenes/data/headsq/quarter.nhdr@20 --loop --seconds 120 \
    --set render.width=32 --set render.height=32 > "$D/life.log" 2> "$D/life.err" &
pid=$!
n=0
while [ ! -e "$D/life/f-000001.png" ] && [ $n -lt 600 ]; do sleep 0.1; n=$((n + 1)); done
kill -HUP $pid; sleep 1; kill -TERM $pid
wait $pid
rc=$?
sed 's/^/     stderr: /' "$D/life.err"
check "SIGHUP reloads, SIGTERM exits 0" [ $rc = 0 ]
check "the reload is said, the volume kept" grep -q 'reloaded scenes/headsq.scene; the volume is kept' "$D/life.err"
check "the counters are printed at SIGTERM" grep -q '^kiosk frames=[1-9]' "$D/life.log"
check "frames were written" [ -s "$D/life/f-000001.png" ]
echo "$fails failure(s)"
[ $fails = 0 ]
