#!/bin/sh
# Knobs, GPIO: a rotary encoder on gpio-sim lines (A=0, B=1, button=2) played in lockstep
# to `voxlum knobs --monitor`: clean turns both ways, contact bounce on either line and at
# the detent, missed edges (both lines change at once), a half-step encoder, and a
# bouncing push button. Counts must be exact.
CASE=knobs_gpio
. /lib/vl/devices.sh
modprobe configfs 2>/dev/null; modprobe gpio-sim
mountpoint -q /sys/kernel/config || mount -t configfs configfs /sys/kernel/config
G=/sys/kernel/config/gpio-sim/vlknobs
if mkdir $G && mkdir $G/bank0 && echo 8 > $G/bank0/num_lines && echo vl-knobs > $G/bank0/label &&
   echo 1 > $G/live; then
  SIM=/sys/devices/platform/$(cat $G/dev_name)/$(cat $G/bank0/chip_name)
  log "gpio-sim: $(cat $G/bank0/chip_name) at $SIM"
else
  fail "gpio-sim configfs setup"; vl_result; exit 0
fi
D=/tmp/knobs_gpio; mkdir -p $D
rep() { i=0; s=; while [ $i -lt $2 ]; do s="$s $1"; i=$((i + 1)); done; echo "$s"; }

run() {   # run NAME SEQUENCE EXPECT [voxlum options...]
  name=$1 seq=$2 expect=$3; shift 3
  log "--- $name: expect $expect"
  vl_devtest_gpio_play --sim $SIM --a 0 --b 1 --button 2 --seq "$seq" --expect "$expect" -- \
    voxlum knobs --monitor --trace "$@" > $D/$name.log 2>&1
  rc=$?
  grep -v '^  | knob=' $D/$name.log
  check "$name: $expect" [ $rc = 0 ]
}

G_ARGS="--gpio vl-knobs:0,1,2 --debounce-ms 50"
# 1. Clean quadrature, clockwise then counter-clockwise (full-step: 4 edges a detent).
run clean "$(rep '1 3 2 0' 30) $(rep '2 3 1 0' 12)" "turn=18 press=0 release=0" $G_ARGS
# 2. Bounce: each line chatters before it settles, and at the detent; none of it counts.
run bounce "$(rep '1 0 1 0 1 3 1 3 2 3 2 0 2 0' 10) $(rep '2 0 2 3 2 3 1 3 1 0 1 0' 6) 1 3 2 0 2 0 2 0" \
  "turn=5 press=0 release=0" $G_ARGS
# 3. Missed edges: the state between is never seen (A and B change together).
run missed "$(rep '1 2 0' 10) 2 3 1 0 $(rep '2 1 0' 4)" "turn=5 press=0 release=0" $G_ARGS
# 4. Half-step encoder (rests at 00 and 11), configured from a board file.
cat > $D/board.conf <<'CONF'
[display]
width = 800
[knobs]
encoder.0.chip = vl-knobs
encoder.0.a = 0
encoder.0.b = 1
encoder.0.button = 2
encoder.0.mode = half
encoder.0.debounce_ms = 50
encoder.0.button_active_low = 0
CONF
run half "$(rep '1 3 2 0' 8) $(rep '2 3 1 0' 3) 1 3 1 3 1" "turn=11 press=0 release=0" --config $D/board.conf
# 5. The push button bounces on press and on release: one press, one release each time.
#    (Its polarity: the level at start, low here, is "released".)
run button "P1 P0 P1 P0 P1 w500 P0 P1 P0 P1 P0 w500 1 3 2 0 P1 w500 2 3 1 0 P0 w500" \
  "turn=0 press=2 release=2" $G_ARGS
# For information only: free-running, one state every 2 ms (TCG timing decides).
vl_devtest_gpio_play --sim $SIM --a 0 --b 1 --seq "$(rep '1 3 2 0' 25)" --free-us 2000 \
  --expect "turn=25 press=0 release=0" -- voxlum knobs --monitor --gpio vl-knobs:0,1 > $D/free.log 2>&1
log "[info, not gating] $(grep 'transitions' $D/free.log)"
for gap in 1000 300; do
  vl_devtest_gpio_play --sim $SIM --a 0 --b 1 --seq "$(rep '1 0 1 0 1 3 1 3 2 3 2 0 2 0' 20)" --free-us $gap \
    --expect "turn=20 press=0 release=0" -- voxlum knobs --monitor --gpio vl-knobs:0,1 > $D/freeb.log 2>&1
  log "[info, not gating] bounce, free-running $gap us: $(grep 'transitions' $D/freeb.log)"
done

echo 0 > $G/live; rmdir $G/bank0 $G
vl_result
