#!/bin/sh
# Soak benchmark for voxlum-kiosk (not a CI test): the real clock, a looping file source,
# random knob turns on two knobs for SOAK_SECONDS (default 600); resident memory sampled
# every SAMPLE_S seconds, and the frames whose latency exceeded the budget from the log.
# usage: bench/soak-kiosk.sh [BUILD_DIR]     (run from the repository root)
# env:   SOAK_SECONDS (600) SAMPLE_S (10) BUDGET_MS (100) RATE (60 slices/s)
#        WIDTH HEIGHT (320 240) SCENE (scenes/headsq.scene) OUT (soak-out) SEED (1)
set -eu
BUILD=${1:-build}
KIOSK=$BUILD/voxlum-kiosk
SOAK_SECONDS=${SOAK_SECONDS:-600} SAMPLE_S=${SAMPLE_S:-10} BUDGET_MS=${BUDGET_MS:-100}
RATE=${RATE:-60} WIDTH=${WIDTH:-320} HEIGHT=${HEIGHT:-240} SEED=${SEED:-1}
SCENE=${SCENE:-scenes/headsq.scene} OUT=${OUT:-soak-out}
[ -x "$KIOSK" ] || { echo "soak-kiosk: $KIOSK not built" >&2; exit 1; }
mkdir -p "$OUT"
cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1)
[ -n "$cpu" ] || cpu=$(sed -n 's/^CPU part[[:space:]]*: //p' /proc/cpuinfo | head -n 1)
echo "cpu: $cpu ($(nproc) cores)"

# random turns: bursts of 1..8 detents, 20..200 ms apart, a pause of 0.2..3 s between
awk -v secs="$SOAK_SECONDS" -v seed="$SEED" 'BEGIN {
    srand(seed); t = 500; print "# random knob input, seed " seed
    while (t < secs * 1000) {
        knob = int(rand() * 2); dir = rand() < 0.5 ? -1 : 1; n = 1 + int(rand() * 8)
        for (i = 0; i < n; i++) { printf "%.0f %d %d\n", t, knob, dir; t += 20 + rand() * 180 }
        t += 200 + rand() * 2800
    } }' > "$OUT/events"
cat > "$OUT/knobs.conf" <<'KNOBS'
[knobs]
knob.0 = opacity_scale
knob.1 = azimuth_deg
knob.1.step = 5
KNOBS
vol=$(sed -n 's/^file *= *//p' "$SCENE" | head -n 1)
"$KIOSK" "$SCENE" --display "file:$OUT/last.png" --source "file:$(dirname "$SCENE")/$vol@$RATE" \
    --loop --knobs "$OUT/knobs.conf" --events "$OUT/events" --clock real \
    --seconds "$SOAK_SECONDS" --budget "$BUDGET_MS" --log "$OUT/log.csv" \
    --set render.width="$WIDTH" --set render.height="$HEIGHT" > "$OUT/out" 2> "$OUT/err" &
pid=$!
echo "t_s,rss_kb" > "$OUT/rss.csv"
t=0
while kill -0 "$pid" 2> /dev/null; do
    rss=$(sed -n 's/^VmRSS:[[:space:]]*\([0-9]*\).*/\1/p' "/proc/$pid/status" 2> /dev/null || true)
    [ -n "$rss" ] && echo "$t,$rss" >> "$OUT/rss.csv"
    sleep "$SAMPLE_S"
    t=$((t + SAMPLE_S))
done
wait "$pid" || { echo "soak-kiosk: the kiosk failed:"; cat "$OUT/err"; exit 1; }
cat "$OUT/out"
echo "resident memory over time (kB):"
awk -F, 'NR > 1 { printf "  %5d s  %8d\n", $1, $2 }' "$OUT/rss.csv"
awk -F, 'NR == 2 { first = $2 } NR > 1 { last = $2; if ($2 > peak) peak = $2 }
    END { printf "rss first %d kB, last %d kB, peak %d kB, growth %d kB\n", first, last, peak, last - first }' "$OUT/rss.csv"
awk -F, -v b="$BUDGET_MS" 'NR > 1 { n++; if ($6 != "") { caused++; if ($6 > b) late++
        lat[caused] = $6 } }
    END { m = 0; for (i = 1; i <= caused; i++) if (lat[i] > m) m = lat[i]
        printf "frames %d, with a cause %d, late (latency > %g ms) %d, worst latency %.1f ms\n", n, caused, b, late, m }' "$OUT/log.csv"
