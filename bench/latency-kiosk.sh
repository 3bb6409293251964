#!/bin/sh
# Knob-to-photon benchmark for voxlum-kiosk (not a CI test): the simulation's clock (it
# advances by each frame's real render and flush time), the CT head, five single detents
# far enough apart that each starts from a refined picture, at each size in SIZES. For
# each turn, from the --log CSV: the latency of the first frame it caused (goal: within
# one budget) and the time from it to the refined frame that follows (goal: within three
# budgets); then the medians and the late count per size.
# usage: bench/latency-kiosk.sh [BUILD_DIR]     (run from the repository root)
# env:   BUDGET_MS (100) SIZES ("320x240 800x480") SCENE (scenes/headsq.scene)
#        OUT (latency-out) THREADS (0: one per core) TURNS (5) EXT (ppm: the file display
#        writes PPM, whose flush is a copy; png adds the encoding of every frame)
set -eu
BUILD=${1:-build}
KIOSK=$BUILD/voxlum-kiosk
BUDGET_MS=${BUDGET_MS:-100} SIZES=${SIZES:-"320x240 800x480"} THREADS=${THREADS:-0}
SCENE=${SCENE:-scenes/headsq.scene} OUT=${OUT:-latency-out} TURNS=${TURNS:-5} EXT=${EXT:-ppm}
[ -x "$KIOSK" ] || { echo "latency-kiosk: $KIOSK not built" >&2; exit 1; }
mkdir -p "$OUT"
cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -n 1)
[ -n "$cpu" ] || cpu=$(sed -n 's/^CPU part[[:space:]]*: //p' /proc/cpuinfo | head -n 1)
echo "cpu: $cpu ($(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg))"
cat > "$OUT/knobs.conf" <<'KNOBS'
[knobs]
knob.0 = opacity_scale
KNOBS
for size in $SIZES; do
    w=${size%x*} h=${size#*x}
    # turns 4 s apart on the simulated clock: each far past idle_ms and the refined frame
    awk -v n="$TURNS" 'BEGIN { for (i = 0; i < n; i++) printf "%d 0 %d\n", 2000 + 4000 * i, i % 2 ? 1 : -1 }' \
        > "$OUT/events-$size"
    "$KIOSK" "$SCENE" --display "file:$OUT/last-$size.$EXT" --overlay off --knobs "$OUT/knobs.conf" \
        --events "$OUT/events-$size" --budget "$BUDGET_MS" --threads "$THREADS" \
        --log "$OUT/log-$size.csv" --set render.width="$w" --set render.height="$h" \
        > "$OUT/out-$size" 2> "$OUT/err-$size"
    # the events' times, then per event the first caused frame and the next refined one
    awk -F, -v b="$BUDGET_MS" -v size="$size" '
        function median(a, k,   i, j, x) {   # insertion sort of a[1..k], then the middle
            for (i = 2; i <= k; i++) { x = a[i]; for (j = i - 1; j >= 1 && a[j] > x; j--) a[j + 1] = a[j]; a[j + 1] = x }
            return a[int((k + 1) / 2)]
        }
        FNR == NR { ev[++n] = $1; next }
        FNR == 1 { next }
        { t[FNR] = $2; kind[FNR] = $3; lat[FNR] = $6; rows = FNR }
        END {
            late = 0; slow = 0
            for (i = 1; i <= n; i++) {
                first = 0; ref = 0
                for (r = 2; r <= rows; r++) {
                    if (!first && lat[r] != "" && t[r] >= ev[i] && t[r] - lat[r] >= ev[i] - 0.001) first = r
                    if (first && !ref && r > first && kind[r] == "refined") ref = r
                }
                if (!first) { printf "%s turn %d at %d ms: no frame\n", size, i, ev[i]; late++; continue }
                refined_ms = ref ? t[ref] - ev[i] : -1
                printf "%s turn %d at %d ms: first frame %s %.1f ms%s; refined after %.1f ms%s\n",
                    size, i, ev[i], kind[first], lat[first], (lat[first] > b ? " LATE" : ""),
                    refined_ms, (refined_ms < 0 || refined_ms > 3 * b) ? " SLOW" : ""
                l[i] = lat[first]; f[i] = refined_ms
                late += lat[first] > b; slow += (refined_ms < 0 || refined_ms > 3 * b)
            }
            printf "%s: median first-frame latency %.1f ms (budget %s), median refined %.1f ms (3 budgets %d); %d of %d late, %d of %d refined late\n",
                size, median(l, n), b, median(f, n), 3 * b, late, n, slow, n
        }' "$OUT/events-$size" "$OUT/log-$size.csv"
done
