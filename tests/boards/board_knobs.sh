#!/bin/sh
# The knob mapping a board file ships does something on the bundled head: each dial moves
# its parameter, the camera dial turns the head (the frame equals `voxlum render` at the
# angle reached, byte for byte), and the buttons step through presets that exist.
# usage: board_knobs.sh VOXLUM SOURCE_DIR WORK_DIR BOARD
set -eu
voxlum=$1 src=$2 work=$3 board=$4
conf=$src/boards/$board/board.conf
scene=$src/scenes/headsq.scene
mkdir -p "$work"
fail() { echo "board_knobs $board: $*" >&2; exit 1; }

# run NAME EVENT_LINES...: the kiosk on the scene's own volume with the board's knobs and
# the given events, one thread, its last frame in NAME.png and its counters in NAME.out.
run() {
    name=$1
    shift
    printf '%s\n' "$@" >"$work/$name.events"
    "$voxlum" kiosk "$scene" --overlay off --knobs "$conf" --display "file:$work/$name.png" \
        --events "$work/$name.events" --frames 12 --threads 1 \
        >"$work/$name.out" 2>"$work/$name.err" || fail "$name: kiosk failed: $(cat "$work/$name.err")"
    grep -q '^kiosk params ' "$work/$name.out" || fail "$name: no params line"
}
param() { grep '^kiosk params ' "$work/$1.out" | tr ' ' '\n' | sed -n "s/^$2=//p"; }
differs() { ! "$voxlum" compare "$work/$1.png" "$work/$2.png" --max-abs 0 >/dev/null 2>&1; }

"$voxlum" render "$scene" -o "$work/scene.png" --threads 1
run still '50 0 0'

# The camera dial (knob 2, 5 degrees a detent): six detents up from the scene's -90.
run turn '100 2 6'
[ "$(param turn elevation_deg)" = -60 ] || fail "turn: elevation_deg is $(param turn elevation_deg), not -60"
"$voxlum" render "$scene" -o "$work/render-60.png" --threads 1 --set camera.elevation=-60
"$voxlum" compare "$work/turn.png" "$work/render-60.png" --max-abs 0 >/dev/null ||
    fail "turn: the frame is not voxlum render at elevation -60"
differs turn scene || fail "turn: the picture did not change"

# The opacity dial (knob 1): ten detents of 0.05 down.
run opacity '100 1 -10'
[ "$(param opacity opacity_scale)" = 0.5 ] || fail "opacity: opacity_scale is $(param opacity opacity_scale)"
differs opacity still || fail "opacity: the picture did not change"

# The window dial (knob 0).
run window '100 0 10'
[ "$(param window window_centre)" != "$(param still window_centre)" ] || fail "window: window_centre did not move"
differs window still || fail "window: the picture did not change"

# Buttons: the dial's push twice reaches preset 2, a third press wraps to the scene's
# table (so there are exactly two presets beyond it, and each changes the picture);
# encoder 1's push steps back from 0 to the last.
run preset1 '100 button 0 press' '120 button 0 release'
run preset2 '100 button 0 press' '120 button 0 release' '200 button 0 press' '220 button 0 release'
run preset0 '100 button 0 press' '120 button 0 release' '200 button 0 press' '220 button 0 release' \
    '300 button 0 press' '320 button 0 release'
run back '100 button 1 press' '120 button 1 release'
[ "$(param preset1 preset)" = 1 ] || fail "preset1: preset is $(param preset1 preset)"
[ "$(param preset2 preset)" = 2 ] || fail "preset2: preset is $(param preset2 preset)"
[ "$(param preset0 preset)" = 0 ] || fail "preset0: preset is $(param preset0 preset)"
[ "$(param back preset)" = 2 ] || fail "back: preset is $(param back preset)"
differs preset1 still || fail "preset 1 looks like the scene's table"
differs preset2 still || fail "preset 2 looks like the scene's table"
differs preset2 preset1 || fail "presets 1 and 2 look the same"
echo "board_knobs $board: ok"
