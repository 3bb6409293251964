#!/bin/sh
# voxlum-kiosk's desktop simulation: its own loop with a file source and scripted knob
# events, PNG frames and the --log CSV. Under a budget no full frame of the test scene
# meets, a turn gives coarse frames and, idle_ms after the last turn, the refined frame,
# which equals `voxlum render` of the mapped scene byte for byte; the latency of every frame
# a knob event caused is logged (and printed here as a figure).
# usage: kiosk_program.sh VOXLUM_KIOSK VOXLUM SOURCE_DIR TMP_DIR
set -u
KIOSK=$1 VOXLUM=$2 SRC=$3 D=$4
rm -rf "$D"; mkdir -p "$D/frames" || exit 1
fails=0
check() { what=$1; shift; if "$@"; then echo "ok   $what"; else echo "FAIL $what"; fails=$((fails + 1)); fi; }
cd "$SRC" || exit 1

# The time scale: a full frame's time F, measured here (sanitizer builds are many times
# slower). The budget is 3/4 F, so that a full frame misses it and coarse frames are
# needed on any machine, and they fit: the kiosk aims its coarse frames at half the
# budget, and the coarsest level costs about 1/100 of a full frame and writing a 256x256
# PNG, the file display's flush, a tenth. The turns: two at 4 F and 5.5 F (each after the
# frame of the one before), a pause longer than idle_ms (3 F), one more at 12 F.
"$VOXLUM" bench scenes/headsq.scene --frames 3 --threads 2 > "$D/bench" || { echo "FAIL bench"; exit 1; }
full_ms=$(sed -n 's/.*median[^0-9]*\([0-9.]*\).*/\1/p' "$D/bench" | head -n 1)
F=$(awk -v f="$full_ms" 'BEGIN { if (f < 20) f = 20; printf "%.0f", f }')
budget=$(awk -v f="$F" 'BEGIN { printf "%.1f", 0.75 * f }')
idle=$((3 * F)) t1=$((4 * F)) t2=$((11 * F / 2)) t3=$((12 * F))
echo "full frame ${full_ms} ms: F ${F} ms, budget ${budget} ms, idle ${idle} ms"
printf '# t_ms knob delta\n%s 0 -1\n%s 0 -1\n%s 0 -1\n' $t1 $t2 $t3 > "$D/events"
cat > "$D/board.conf" <<BOARD
[board]
name = desktop-test
[render]
tile = 32
[kiosk]
idle_ms = $idle
overlay = off
[knobs]
knob.0 = opacity_scale
knob.0.step = 0.125
BOARD

"$KIOSK" scenes/headsq.scene --board "$D/board.conf" --threads 2 \
    --display "file:$D/frames/f-%04d.png" --events "$D/events" --budget "$budget" \
    --log "$D/log.csv" > "$D/out" 2> "$D/err"
rc=$?
cat "$D/out" "$D/err" "$D/log.csv"
check "voxlum-kiosk exits 0" [ $rc = 0 ]
check "the log's header" [ "$(head -n 1 "$D/log.csv")" = "frame,t_ms,kind,render_ms,tiles,latency_ms" ]
check "one row per frame written" [ "$(($(wc -l < "$D/log.csv") - 1))" = "$(ls "$D"/frames | wc -l)" ]
check "every row has six fields, kind coarse or refined" awk -F, 'NR > 1 && (NF != 6 || ($3 != "coarse" && $3 != "refined")) { bad = 1 } END { exit bad }' "$D/log.csv"
# the turns at 100 and 600 ms: a coarse frame for each, then a refined one
check "coarse frames while the knob turns" [ "$(grep -c ',coarse,' "$D/log.csv")" -ge 2 ]
check "each run of coarse frames is followed by a refined one" awk -F, '
    NR > 1 { if ($3 == "coarse") open = 1; else if (open) { refined++; open = 0 } }
    END { exit !(refined >= 2 && !open) }' "$D/log.csv"
check "the refined frame after a turn comes at least idle_ms after it, without a cause" awk -F, -v t2=$t2 -v idle=$idle '
    NR > 1 && $3 == "refined" && prev == "coarse" { if ($6 != "" || $2 < t2 + idle) bad = 1; seen++ }
    NR > 1 { prev = $3 } END { exit bad || !seen }' "$D/log.csv"
# Whether they fit the budget depends on the machine's load (the clock advances by real
# render times), so the latencies are reported, not asserted: bench/soak-kiosk.sh and
# docs/kiosk.md measure them.
check "frames a knob caused carry their latency" awk -F, -v t1=$t1 '
    NR > 1 && $2 >= t1 && $6 != "" { n++ } END { exit n < 2 }' "$D/log.csv"
awk -F, -v b="$budget" -v t1=$t1 'NR > 1 && $2 >= t1 && $6 != "" {
    printf "figure: knob-caused frame %s (%s): latency %s ms, budget %s ms\n", $1, $3, $6, b }' \
    "$D/log.csv"
check "the knob reached 0.625" grep -q 'opacity_scale=0.625 ' "$D/out"
# the expected scene: every opacity x 0.625 (exact in binary: 5/8)
sed -e "s|^file = .*|file = $SRC/scenes/data/headsq/quarter.nhdr|" \
    -e 's|^\(point = [0-9]* *[0-9.]* *[0-9.]* *[0-9.]* *\)0\.01$|\10.00625|' \
    -e 's|^\(point = [0-9]* *[0-9.]* *[0-9.]* *[0-9.]* *\)0\.03$|\10.01875|' \
    -e 's|^\(point = [0-9]* *[0-9.]* *[0-9.]* *[0-9.]* *\)0\.3$|\10.1875|' \
    -e 's|^\(point = [0-9]* *[0-9.]* *[0-9.]* *[0-9.]* *\)0\.8$|\10.5|' \
    scenes/headsq.scene > "$D/expected.scene"
"$VOXLUM" render "$D/expected.scene" -o "$D/expected.png" || { echo "FAIL render"; exit 1; }
last=$(ls "$D"/frames/f-*.png | tail -n 1)
check "the last (refined) frame equals voxlum render of the mapped scene" cmp "$last" "$D/expected.png"
# a coarse frame differs from it (it is coarse)
first_coarse=$(awk -F, 'NR > 1 && $3 == "coarse" { print $1; exit }' "$D/log.csv")
check "a coarse frame is not the refined picture" sh -c "! cmp -s '$D/frames/f-$(printf %04d "$first_coarse").png' '$D/expected.png'"
check "the program does not link the desktop tools" sh -c "! nm '$KIOSK' 2>/dev/null | grep -q -e vl_reference_render -e vl_cli_"
echo "$fails failure(s)"
[ $fails = 0 ]
