#!/usr/bin/env bash
# bench/peers.sh - voxlum against other CPU volume renderers on one scene.
#
# In one run:
#   1. runs the peers' harness ($PEERS_DIR/run.sh: VolPack, VTK's fixed-point ray
#      caster, a naive float ray caster) and keeps its table;
#   2. puts the same volumes into scenes/peers/data/ and times `voxlum bench` on
#      scenes/peers/{shells,blobs,brainsmall}.scene at 1 and 2 threads, for
#      render.algorithm = raycast and shells;
#   3. renders `voxlum reference` once per scene and measures the PSNR of voxlum's
#      image and of every peer's image against it (`voxlum compare`);
#   4. prints one table, and the ratios against the performance goals.
# `bench/peers.sh cost` instead counts the instructions per sample of voxlum's sample
# loops under callgrind (shells, 128 x 128, one frame, one thread). See bench/README.md.
# `bench/peers.sh compare` instead times a baseline voxlum (BASELINE, or a Release build
# of BASELINE_COMMIT made under $OUT) and VOXLUM alternately on the same scenes, ROUNDS
# rounds, and prints per scene, algorithm and thread count the median over the rounds of
# each binary's median frame time, and their ratio (the peers' harness is not run).
#
# Environment (defaults in brackets):
#   PEERS_DIR       required: the directory of the peers' harness (holds run.sh)
#   FRAMES [15]     timed frames per run, after one untimed warm-up frame
#   VOXLUM [build/voxlum]  the voxlum binary; the default one is built (Release)
#                   if it is missing
#   OUT [/tmp/voxlum-peers]  logs, images, references and the tables
#   PEERS_BUILD [$OUT/peers-build], PEERS_DATA [$OUT/peers-data]
#                   the harness's BUILD and DATA directories
#   INSTALL [1]     1 = apt-get install missing Debian packages; 0 = only report them
#   SKIP_PEERS [0]  1 = reuse the harness output already in $OUT (voxlum part only)
#   ROUNDS [5], BASELINE, BASELINE_COMMIT [217735d]  compare mode (see above)
#   QUIET [off]     e.g. 0.2: before the peers and before voxlum, wait (at most
#                   QUIET_WAIT [900] s) until other processes use at most this many
#                   cores over 5 s
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
SCENES="$ROOT/scenes/peers"
: "${PEERS_DIR:?set PEERS_DIR to the directory of the peers harness (the one with run.sh)}"
PEERS_DIR=$(cd "$PEERS_DIR" && pwd)
FRAMES=${FRAMES:-15}
OUT=${OUT:-/tmp/voxlum-peers}
PEERS_BUILD=${PEERS_BUILD:-$OUT/peers-build}
PEERS_DATA=${PEERS_DATA:-$OUT/peers-data}
INSTALL=${INSTALL:-1}
SKIP_PEERS=${SKIP_PEERS:-0}
VOXLUM_DEFAULT="$ROOT/build/voxlum"
VOXLUM=${VOXLUM:-$VOXLUM_DEFAULT}
BRAIN_DEN=/usr/share/doc/libvolpack1-dev/examples/brainsmall.den
PACKAGES="libvolpack1-dev libvtk9-dev xvfb xauth cmake gcc g++ pkg-config"

# The scenes in scenes/peers/ are fixed to the harness's default view and size.
W=512 H=512 AX=-20 AY=30
# scene name : the harness's volume name
VOLUMES="shells:shells_256x256x256 blobs:blobs_256x256x256 brainsmall:brainsmall_128x128x84"
ALGORITHMS="raycast shells"
THREADS="1 2"

log() { echo "peers.sh: $*" >&2; }
die() { log "$*"; exit 1; }

MODE=${1:-run}
case $MODE in
    run | cost | compare) ;;
    *) die "usage: PEERS_DIR=DIR bench/peers.sh [cost | compare]" ;;
esac
[ "$MODE" = cost ] && PACKAGES="$PACKAGES valgrind"
[ "$MODE" = compare ] && PACKAGES="libvolpack1-dev cmake gcc"

# ---- packages ----------------------------------------------------------------------
missing=""
for p in $PACKAGES; do
    dpkg -s "$p" 2>/dev/null | grep -q '^Status: install ok installed' || missing="$missing $p"
done
if [ -n "$missing" ]; then
    [ "$INSTALL" = 1 ] || die "missing Debian packages:$missing (rerun with INSTALL=1)"
    log "installing$missing"
    sudo=""
    [ "$(id -u)" = 0 ] || sudo=sudo
    $sudo apt-get update -q >&2
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends \
        $missing >&2
fi
[ -f "$BRAIN_DEN" ] || die "$BRAIN_DEN is missing (package libvolpack1-dev)"

# ---- voxlum --------------------------------------------------------------------------
if [ ! -x "$VOXLUM" ]; then
    [ "$VOXLUM" = "$VOXLUM_DEFAULT" ] || die "VOXLUM=$VOXLUM is not an executable"
    log "building $VOXLUM (Release)"
    cmake -S "$ROOT" -B "$ROOT/build" -DCMAKE_BUILD_TYPE=Release >&2
    cmake --build "$ROOT/build" --target voxlum -j "$(nproc)" >&2
fi
VOXLUM_BUILD_TYPE=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' \
    "$(dirname "$VOXLUM")/CMakeCache.txt" 2>/dev/null || true)
VOXLUM_SOURCE=$(sed -n 's/^CMAKE_HOME_DIRECTORY:[A-Z]*=//p' \
    "$(dirname "$VOXLUM")/CMakeCache.txt" 2>/dev/null || true)

mkdir -p "$OUT/logs" "$OUT/images"

# json_get FILE KEY: a number from a flat one-line JSON object (null when absent)
json_get() {
    sed -n 's/.*"'"$2"'": *\([^,}]*\).*/\1/p' "$1" | head -1
}

# ---- cost per sample -------------------------------------------------------------------
# Instructions (callgrind Ir, inclusive, so with the SIMD sampler they call) of the
# sample-loop functions (ftb_*, group_*, shells_* and their chunked and grey kinds ftbc_*,
# ftbg_*, ftbcg_*, ..., as src/loop_kinds.h names them) in src/raycast_loops.c,
# over the warm-up and the one timed frame, divided by the samples of those two frames
# ("samples" below counts both frames).
if [ "$MODE" = cost ]; then
    W_COST=${W_COST:-128}
    for v in shells_256x256x256; do
        if [ ! -f "$SCENES/data/$v.u8" ]; then
            cc -O2 -o "$OUT/make_volumes" "$PEERS_DIR/make_volumes.c" -lm
            "$OUT/make_volumes" "$SCENES/data" 256 >/dev/null
        fi
    done
    printf '%-9s %-7s %7s %10s %11s %9s %11s %9s\n' algorithm scene image samples \
        loop_Ir Ir/sample frame_Ir Ir/sample
    for alg in $ALGORITHMS; do
        cg="$OUT/logs/callgrind.$alg.out"
        valgrind --tool=callgrind --callgrind-out-file="$cg" "$VOXLUM" bench \
            "$SCENES/shells.scene" --frames 1 --threads 1 --json \
            --set render.width="$W_COST" --set render.height="$W_COST" \
            --set camera.pixel_size=fit --set render.algorithm="$alg" \
            >"$OUT/logs/callgrind.$alg.json" 2>"$OUT/logs/callgrind.$alg.log"
        samples=$(json_get "$OUT/logs/callgrind.$alg.json" samples)
        callgrind_annotate --inclusive=yes --threshold=100 "$cg" >"$cg.txt" 2>/dev/null
        # the loops themselves, and the whole frame (ray setup and tiles included)
        ir=$(awk '/:(ftb|shells|group)c?g?_[a-z0-9]+_[a-z0-9]+ \[/ { gsub(",", "", $1); s += $1 } END { print s + 0 }' "$cg.txt")
        frame=$(awk '/:vl_cli_render_frame \[/ { gsub(",", "", $1); print $1; exit }' "$cg.txt")
        printf '%-9s %-7s %7s %10s %11s %9.1f %11s %9.1f\n' "$alg" shells "${W_COST}x$W_COST" \
            "$((2 * samples))" "$ir" "$(awk -v i="$ir" -v s="$samples" 'BEGIN {print i / (2 * s)}')" \
            "$frame" "$(awk -v i="$frame" -v s="$samples" 'BEGIN {print i / (2 * s)}')"
    done
    exit 0
fi

# ---- baseline against the current binary -------------------------------------------------
# Each round runs every scene x algorithm x thread count once with each binary, the
# baseline first in odd rounds and second in even ones, so that a slow spell of the
# machine falls on both; a binary's figure is the median over the rounds of its runs'
# median frame times.
if [ "$MODE" = compare ]; then
    ROUNDS=${ROUNDS:-5}
    BASELINE_COMMIT=${BASELINE_COMMIT:-217735d}
    if [ -z "${BASELINE:-}" ]; then
        BASELINE="$OUT/baseline-build/voxlum"
        if [ ! -x "$BASELINE" ]; then
            log "building $BASELINE_COMMIT (Release) in $OUT/baseline-build"
            rm -rf "$OUT/baseline-src" && mkdir -p "$OUT/baseline-src"
            git -C "$ROOT" archive "$BASELINE_COMMIT" | tar -x -C "$OUT/baseline-src"
            cmake -S "$OUT/baseline-src" -B "$OUT/baseline-build" -DCMAKE_BUILD_TYPE=Release >&2
            cmake --build "$OUT/baseline-build" --target voxlum -j "$(nproc)" >&2
        fi
    fi
    [ -x "$BASELINE" ] || die "BASELINE=$BASELINE is not an executable"
    mkdir -p "$SCENES/data"
    for v in shells_256x256x256 blobs_256x256x256; do
        if [ ! -f "$SCENES/data/$v.u8" ]; then
            cc -O2 -o "$OUT/make_volumes" "$PEERS_DIR/make_volumes.c" -lm
            "$OUT/make_volumes" "$SCENES/data" 256 >/dev/null
        fi
    done
    ln -sf "$BRAIN_DEN" "$SCENES/data/brainsmall.den"
    declare -A RUNS
    t_start=$(date +%s)
    busy0=$(awk '$1 == "cpu" {print $2 + $3 + $4 + $7 + $8 + $9; exit}' /proc/stat)
    for round in $(seq 1 "$ROUNDS"); do
        order="base cur"
        [ $((round % 2)) = 0 ] && order="cur base"
        for spec in $VOLUMES; do
            scene=${spec%%:*}
            for alg in $ALGORITHMS; do
                for thr in $THREADS; do
                    for who in $order; do
                        bin=$VOXLUM
                        [ "$who" = base ] && bin=$BASELINE
                        j="$OUT/logs/compare_${who}_${alg}_t${thr}_${scene}_r$round.json"
                        "$bin" bench "$SCENES/$scene.scene" --frames "$FRAMES" --threads "$thr" \
                            --json --set render.algorithm="$alg" >"$j"
                        RUNS["$who/$scene/$alg/$thr"]+=" $(json_get "$j" median_ms)"
                    done
                done
            done
        done
        log "round $round of $ROUNDS done"
    done
    busy1=$(awk '$1 == "cpu" {print $2 + $3 + $4 + $7 + $8 + $9; exit}' /proc/stat)
    median() { tr ' ' '\n' | awk 'NF' | sort -g | awk '{a[NR] = $1} END {
        print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }
    {
        echo "baseline against current: $(date -u '+%Y-%m-%d %H:%M UTC')"
        echo "machine: $(nproc) cores, $(awk -F': ' '/model name/ {print $2; exit}' /proc/cpuinfo)"
        echo "load: all processes (these runs included) used $(awk -v a="$busy0" -v b="$busy1" \
            -v hz="$(getconf CLK_TCK)" -v s="$(($(date +%s) - t_start))" \
            'BEGIN {printf "%.2f", (b - a) / hz / (s > 0 ? s : 1)}') cores on average"
        echo "baseline: $BASELINE"
        echo "current:  $VOXLUM"
        echo "$ROUNDS rounds, alternating; each run $FRAMES timed frames after 1 warm-up;"
        echo "ms = median over the rounds of the run's median frame time; ratio = current / baseline"
        echo
        printf '%-10s %-8s %3s %12s %12s %7s  %s\n' scene alg thr baseline_ms current_ms ratio \
            "current's runs (ms)"
        for spec in $VOLUMES; do
            scene=${spec%%:*}
            for alg in $ALGORITHMS; do
                for thr in $THREADS; do
                    b=$(echo "${RUNS["base/$scene/$alg/$thr"]}" | median)
                    c=$(echo "${RUNS["cur/$scene/$alg/$thr"]}" | median)
                    printf '%-10s %-8s %3s %12.2f %12.2f %7.3f %s\n' "$scene" "$alg" "$thr" \
                        "$b" "$c" "$(awk -v b="$b" -v c="$c" 'BEGIN {print c / b}')" \
                        "${RUNS["cur/$scene/$alg/$thr"]}"
                done
            done
        done
    } | tee "$OUT/compare.txt"
    exit 0
fi

# ---- how busy the machine is ---------------------------------------------------------------
# The CPU time of everything (/proc/stat, steal included) minus this script's own
# children (bash's `times`), per second of wall time: the cores other processes took.
HZ=$(getconf CLK_TCK)
mark() {  # mark NAME: remember the machine's busy time, our own CPU time and the clock
    local busy own
    busy=$(awk '$1 == "cpu" {print $2 + $3 + $4 + $7 + $8 + $9; exit}' /proc/stat)
    times >"$OUT/logs/times.txt"
    own=$(awk 'NR == 2 {
        for (i = 1; i <= 2; i++) { split($i, a, /[ms]/); s += a[1] * 60 + a[2] } print s }' \
        "$OUT/logs/times.txt")
    eval "MARK_$1=\"$busy $own $(date +%s.%N)\""
}
others() {  # others FROM TO: cores used by other processes between two marks
    local a b
    eval "a=\$MARK_$1 b=\$MARK_$2"
    awk -v a="$a" -v b="$b" -v hz="$HZ" 'BEGIN {
        split(a, x, " "); split(b, y, " ")
        printf "%.2f", ((y[1] - x[1]) / hz - (y[2] - x[2])) / (y[3] - x[3]) }'
}
wait_quiet() {  # wait_quiet WHAT
    [ -n "${QUIET:-}" ] || return 0
    local t0 busy
    t0=$(date +%s)
    while :; do
        mark q0; sleep 5; mark q1
        busy=$(others q0 q1)
        awk -v b="$busy" -v q="$QUIET" 'BEGIN {exit !(b <= q)}' && break
        if [ $(($(date +%s) - t0)) -ge "${QUIET_WAIT:-900}" ]; then
            log "other processes still use $busy cores; going on with $1 anyway"
            return 0
        fi
        log "other processes use $busy cores; waiting before $1 ..."
    done
    log "other processes use $busy cores: starting $1"
}

# ---- 1. the peers --------------------------------------------------------------------
wait_quiet "the peers"
mark start
if [ "$SKIP_PEERS" != 1 ]; then
    log "running $PEERS_DIR/run.sh (FRAMES=$FRAMES) ..."
    env FRAMES="$FRAMES" W=$W H=$H AX=$AX AY=$AY BUILD="$PEERS_BUILD" DATA="$PEERS_DATA" \
        INSTALL="$INSTALL" "$PEERS_DIR/run.sh" >"$OUT/peers.txt"
fi
[ -s "$OUT/peers.txt" ] || die "no harness output in $OUT/peers.txt"
mark peers

# ---- 2. the volumes for scenes/peers --------------------------------------------------
# The synthetic volumes from the harness's own generator (deterministic), checked
# against the files the peers rendered; the MRI head linked from VolPack's package.
mkdir -p "$SCENES/data"
for v in shells_256x256x256 blobs_256x256x256; do
    if ! cmp -s "$PEERS_DATA/$v.u8" "$SCENES/data/$v.u8"; then
        "$PEERS_BUILD/make_volumes" "$SCENES/data" 256 >/dev/null
        break
    fi
done
for v in shells_256x256x256 blobs_256x256x256; do
    cmp -s "$PEERS_DATA/$v.u8" "$SCENES/data/$v.u8" ||
        die "$SCENES/data/$v.u8 differs from the peers' $PEERS_DATA/$v.u8"
done
ln -sf "$BRAIN_DEN" "$SCENES/data/brainsmall.den"

# ---- voxlum timing ---------------------------------------------------------------------
wait_quiet voxlum
mark voxlum0

for spec in $VOLUMES; do
    scene=${spec%%:*}
    for alg in $ALGORITHMS; do
        for thr in $THREADS; do
            log "voxlum bench $scene.scene, $alg, $thr thread(s) ..."
            "$VOXLUM" bench "$SCENES/$scene.scene" --frames "$FRAMES" --threads "$thr" --json \
                --set render.algorithm="$alg" >"$OUT/logs/voxlum_${alg}_t${thr}_$scene.json"
        done
    done
done
mark voxlum1

# ---- 3. references and PSNR -----------------------------------------------------------
# psnr A B: dB, "inf" for identical images
psnr() {
    "$VOXLUM" compare "$1" "$2" --json >"$OUT/logs/compare.json"
    local p
    p=$(json_get "$OUT/logs/compare.json" psnr_db)
    [ "$p" = null ] && p=inf
    echo "$p"
}

declare -A PSNR PSNR8
for spec in $VOLUMES; do
    scene=${spec%%:*}
    vname=${spec#*:}
    ref="$OUT/images/reference_$scene.pfm"
    log "voxlum reference $scene.scene ..."
    "$VOXLUM" reference "$SCENES/$scene.scene" -o "$ref" >"$OUT/logs/reference_$scene.txt"
    for alg in $ALGORITHMS; do
        img="$OUT/images/voxlum_${alg}_$scene"
        "$VOXLUM" render "$SCENES/$scene.scene" --set render.algorithm="$alg" -o "$img.pfm" >/dev/null
        "$VOXLUM" render "$SCENES/$scene.scene" --set render.algorithm="$alg" -o "$img.pgm" >/dev/null
        PSNR["voxlum $alg/$scene"]=$(psnr "$ref" "$img.pfm")
        PSNR8["voxlum $alg/$scene"]=$(psnr "$ref" "$img.pgm")
    done
    for pair in "naive_ref (-O2):naive_ref" "naive_ref (-O3 -march=native):naive_ref_native" \
        "volpack classified:volpack_classified" "volpack raw:volpack_raw" \
        "vtk fixedpoint/1:vtk_t1" "vtk fixedpoint/2:vtk_t2"; do
        name=${pair%%:*}
        img="$PEERS_BUILD/images/${pair#*:}_$vname.pgm"
        [ -f "$img" ] || continue
        PSNR["$name/$scene"]=$(psnr "$ref" "$img")
        PSNR8["$name/$scene"]=${PSNR["$name/$scene"]}
    done
done

# ---- 4. the table ----------------------------------------------------------------------
declare -A MED NOMINAL
ROWS=()
SPREAD=1.10  # a row whose median is this much above its minimum is marked as disturbed
DISTURBED=0
row() {  # renderer scene threads median min max nominal psnr psnr8 note
    local note=${10}
    if awk -v m="$4" -v n="$5" -v s="$SPREAD" 'BEGIN {exit !(n > 0 && m > s * n)}'; then
        note="$note; DISTURBED: median $(awk -v m="$4" -v n="$5" 'BEGIN {printf "%.2f", m / n}') x min"
        DISTURBED=$((DISTURBED + 1))
    fi
    ROWS+=("$(printf '%-29s %-10s %3s %9.2f %9.2f %9.2f %8.0f %7s %7s  %s' "$1" "$2" "$3" \
        "$4" "$5" "$6" "$(awk -v s="$7" -v t="$4" 'BEGIN {print s / (t * 1000)}')" \
        "$8" "$9" "$note")")
}
fmt_db() { [ -n "$1" ] && printf '%.2f' "$1" 2>/dev/null || echo -; }

for spec in $VOLUMES; do
    scene=${spec%%:*}
    vname=${spec#*:}
    # the harness's rows: the peer name is 29 characters wide, then
    # volume image thr median min max Msamples Msamp/s PSNR notes
    while IFS='|' read -r peer thr med min max msamples; do
        nominal=$(awk -v m="$msamples" 'BEGIN {printf "%.0f", m * 1e6}')
        NOMINAL[$scene]=$nominal
        key="$peer"
        [ "$peer" = "vtk fixedpoint" ] && key="vtk fixedpoint/$thr"
        MED["$key/$scene"]=$med
        row "$peer" "$scene" "$thr" "$med" "$min" "$max" "$nominal" \
            "$(fmt_db "${PSNR["$key/$scene"]:-}")" "$(fmt_db "${PSNR8["$key/$scene"]:-}")" "8-bit PGM"
    done < <(awk -v v="$vname" '/^(naive_ref|volpack|vtk)/ {
                 peer = substr($0, 1, 29); sub(/ +$/, "", peer)
                 split(substr($0, 31), f, " ")
                 if (f[1] == v) printf "%s|%s|%s|%s|%s|%s\n", peer, f[3], f[4], f[5], f[6], f[7]
             }' "$OUT/peers.txt")
    [ -n "${NOMINAL[$scene]:-}" ] || die "no rows for $vname in $OUT/peers.txt"
    for alg in $ALGORITHMS; do
        for thr in $THREADS; do
            j="$OUT/logs/voxlum_${alg}_t${thr}_$scene.json"
            med=$(json_get "$j" median_ms)
            MED["voxlum $alg/$thr/$scene"]=$med
            taken=$(json_get "$j" samples)
            own=$(json_get "$j" nominal_samples)
            row "voxlum $alg" "$scene" "$thr" "$med" "$(json_get "$j" min_ms)" \
                "$(json_get "$j" max_ms)" "${NOMINAL[$scene]}" \
                "$(fmt_db "${PSNR["voxlum $alg/$scene"]}")" \
                "$(fmt_db "${PSNR8["voxlum $alg/$scene"]}")" \
                "$(awk -v a="$taken" -v b="$own" -v t="$med" 'BEGIN {
                    printf "taken %.2fM samples (%.0f M/s); own nominal %.2fM", a / 1e6, a / (t * 1000), b / 1e6 }')"
        done
    done
done

ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (a == "" || b == "" || b + 0 == 0) print "-"; else printf "%.2f", a / b }'; }

{
    echo "voxlum against the peers: $(date -u '+%Y-%m-%d %H:%M UTC')"
    echo "machine: $(nproc) cores, $(awk -F': ' '/model name/ {print $2; exit}' /proc/cpuinfo)"
    [ "$SKIP_PEERS" = 1 ] || peers_others="$(others start peers) cores during the peers' run, "
    echo "noise: other processes used ${peers_others:-}$(others voxlum0 voxlum1) cores during voxlum's timing"
    echo "voxlum: $VOXLUM (${VOXLUM_BUILD_TYPE:-unknown build type}, built $(date -u -r "$VOXLUM" '+%Y-%m-%d %H:%M UTC') from ${VOXLUM_SOURCE:-?})"
    echo "scene: ${W}x${H}, ax=$AX ay=$AY deg (scenes/peers/*.scene); $FRAMES timed frames after 1 warm-up"
    echo "Msamp/s = the PEERS' nominal samples per frame (1-voxel steps inside [0, N-1]^3, nothing"
    echo "          skipped; the same count for every row) / median time. voxlum's own nominal"
    echo "          count (box [0, N]^3) and the samples it really took are in the notes."
    echo "PSNR    = dB against voxlum's double-precision reference (voxlum reference); peers:"
    echo "          their 8-bit PGM; voxlum: the float PFM (PSNR) and the 8-bit grey8 PGM (PSNR8)"
    echo
    printf '%-29s %-10s %3s %9s %9s %9s %8s %7s %7s  %s\n' renderer volume thr median_ms \
        min_ms max_ms Msamp/s PSNR PSNR8 notes
    for r in "${ROWS[@]}"; do echo "$r"; done
    echo "rows whose median is more than $SPREAD x their minimum (the machine slowed during"
    echo "them; their ratios are not to be trusted): $DISTURBED"
    echo
    echo "ratios of median times (voxlum / peer: below 1 voxlum is faster); goals: vs VTK at"
    echo "1 thread <= 0.33 (256^3), vs VolPack raw <= 1, 2-thread speed-up >= 1.8, PSNR >= 48 dB;"
    echo "stretch: vs VolPack classified <= 1"
    printf '%-10s %-8s %9s %9s %11s %11s %12s %12s %9s %7s\n' volume voxlum t1/vtk1 t2/vtk2 \
        t1/vp_raw t2/vp_raw t1/vp_class t2/vp_class speedup PSNR
    for spec in $VOLUMES; do
        scene=${spec%%:*}
        for alg in $ALGORITHMS; do
            t1=${MED["voxlum $alg/1/$scene"]}
            t2=${MED["voxlum $alg/2/$scene"]}
            printf '%-10s %-8s %9s %9s %11s %11s %12s %12s %9s %7s\n' "$scene" "$alg" \
                "$(ratio "$t1" "${MED["vtk fixedpoint/1/$scene"]:-}")" \
                "$(ratio "$t2" "${MED["vtk fixedpoint/2/$scene"]:-}")" \
                "$(ratio "$t1" "${MED["volpack raw/$scene"]:-}")" \
                "$(ratio "$t2" "${MED["volpack raw/$scene"]:-}")" \
                "$(ratio "$t1" "${MED["volpack classified/$scene"]:-}")" \
                "$(ratio "$t2" "${MED["volpack classified/$scene"]:-}")" \
                "$(ratio "$t1" "$t2")" "$(fmt_db "${PSNR["voxlum $alg/$scene"]}")"
        done
    done
} | tee "$OUT/table.txt"
log "harness table: $OUT/peers.txt; combined table: $OUT/table.txt"
