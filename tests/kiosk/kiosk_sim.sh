#!/bin/sh
# The kiosk's desktop simulation: the CT head streamed slice by slice at 200 slices/s
# while a scripted opacity knob turns two detents down (x0.5). The last frame must equal,
# byte for byte, `voxlum render` of the scene with every opacity halved; every slice must
# have arrived and been shown; and the first frame (one slice in) must differ from it.
# usage: kiosk_sim.sh VOXLUM SOURCE_DIR TMP_DIR
set -u
VOXLUM=$1 SRC=$2 D=$3
rm -rf "$D"; mkdir -p "$D/frames" || exit 1
fails=0
check() { what=$1; shift; if "$@"; then echo "ok   $what"; else echo "FAIL $what"; fails=$((fails + 1)); fi; }

cat > "$D/events" <<'EV'
# t_ms knob delta | t_ms button knob[.b] press|release
100 0 -1
150 button 0 press
180 button 0 release
300 0 -1
EV
printf '[knobs]\nknob.0 = opacity_scale\nknob.0.step = 0.25\n' > "$D/knobs.conf"
# the expected scene: scenes/headsq.scene with every opacity halved (exact in binary)
sed -e "s|^file = .*|file = $SRC/scenes/data/headsq/quarter.nhdr|" \
    -e 's|^\(point = [0-9]* *[0-9.]* *[0-9.]* *[0-9.]* *\)0\.01$|\10.005|' \
    -e 's|^\(point = [0-9]* *[0-9.]* *[0-9.]* *[0-9.]* *\)0\.03$|\10.015|' \
    -e 's|^\(point = [0-9]* *[0-9.]* *[0-9.]* *[0-9.]* *\)0\.3$|\10.15|' \
    -e 's|^\(point = [0-9]* *[0-9.]* *[0-9.]* *[0-9.]* *\)0\.8$|\10.4|' \
    "$SRC/scenes/headsq.scene" > "$D/expected.scene"
check "the expected scene halves four opacities" [ "$(diff "$SRC/scenes/headsq.scene" "$D/expected.scene" | grep -c '^>')" = 5 ]

cd "$SRC" || exit 1
# virtual time: the stream needs 0.47 s and the knob 0.3 s; the run ends once nothing
# more can happen (the last refined frame shown)
"$VOXLUM" kiosk scenes/headsq.scene --overlay off --display "file:$D/frames/frame-%04d.png" \
    --source file:scenes/data/headsq/quarter.nhdr@200 --knobs "$D/knobs.conf" \
    --events "$D/events" > "$D/log" 2> "$D/err"
rc=$?
cat "$D/log" "$D/err"
check "kiosk exits 0 at the end" [ $rc = 0 ]
check "every slice arrived, none dropped" grep -q 'received=93 committed=93 dropped=0' "$D/log"
check "every slice was shown" grep -q 'slices_shown=93 ' "$D/log"
check "four knob events, the two turns in one or two parameter changes" grep -Eq 'knob_events=4 param_changes=[12] ' "$D/log"
check "opacity scale reached 0.5" grep -q 'opacity_scale=0.5 ' "$D/log"
check "the source's end is logged once" [ "$(grep -c 'last slice' "$D/err")" = 1 ]
last=$(ls "$D"/frames/frame-*.png | tail -n 1)
first=$D/frames/frame-0000.png
"$VOXLUM" render "$D/expected.scene" -o "$D/expected.png" || { echo "FAIL render"; exit 1; }
check "the last frame equals voxlum render of the mapped scene, byte for byte" cmp "$last" "$D/expected.png"
check "the first frame (before all slices) differs from the last" sh -c "! cmp -s '$first' '$last'"
check "and the unturned scene differs too" sh -c \
    "'$VOXLUM' render scenes/headsq.scene -o '$D/start.png' && ! cmp -s '$D/start.png' '$last'"
# only the last frame: a pattern without a number
"$VOXLUM" kiosk scenes/headsq.scene --overlay off --display "file:$D/last.png" \
    --source file:scenes/data/headsq/quarter.nhdr@200 --knobs "$D/knobs.conf" \
    --events "$D/events" > /dev/null 2>&1
check "file:last.png holds the same last frame" cmp "$D/last.png" "$D/expected.png"
echo "$fails failure(s)"
[ $fails = 0 ]
