#!/bin/bash
# Hostile input through the CLI: every case runs under `timeout` (and a memory limit when
# the build is not sanitized), and must end with the expected exit status, exactly one
# line on stderr naming the problem, and no NaN or infinite pixel in what it wrote.
# usage: run_hostile.sh VOXLUM SOURCE_DIR WORK_DIR [MEMORY_LIMIT_KB, 0 = none]
set -u
voxlum=$1 src=$2 work=$3 mem_kb=${4:-0}
rm -rf "$work" && mkdir -p "$work/d/inner" || exit 2
cd "$work" || exit 2
failures=0 cases=0
head="$src/scenes/data/headsq/quarter.nhdr"

# expect STATUS PATTERN -- COMMAND...: STATUS "fail" means any non-zero status.
expect() {
    local want=$1 pattern=$2
    shift 3
    cases=$((cases + 1))
    (
        if [ "$mem_kb" != 0 ]; then ulimit -v "$mem_kb"; fi
        exec timeout 60 "$@" >out.txt 2>err.txt </dev/null
    )
    local rc=$? lines
    lines=$(wc -l <err.txt)
    local bad=""
    if [ $rc -eq 124 ]; then bad="hung (timeout)"
    elif [ "$want" = fail ] && [ $rc -eq 0 ]; then bad="exit 0, expected an error"
    elif [ "$want" != fail ] && [ $rc -ne "$want" ]; then bad="exit $rc, expected $want"
    elif [ $rc -ge 128 ]; then bad="killed by signal $((rc - 128))"
    elif [ "$want" = fail ] && [ "$lines" -ne 1 ]; then bad="$lines lines on stderr, expected 1"
    elif [ -n "$pattern" ] && ! grep -qE -- "$pattern" err.txt; then bad="stderr lacks /$pattern/"
    elif LC_ALL=C grep -q $'[\x01-\x08\x0b-\x1f\x7f]' err.txt; then bad="raw control bytes on stderr"
    fi
    if [ -n "$bad" ]; then
        echo "FAIL: $*: $bad"
        sed 's/^/  stderr: /' err.txt | head -3
        failures=$((failures + 1))
    fi
}

# A PFM written by an accepted case holds only finite pixels (the reader refuses others).
finite_pfm() {
    cases=$((cases + 1))
    if [ -f "$1" ] && ! "$voxlum" compare "$1" "$1" >/dev/null 2>cmp.txt; then
        echo "FAIL: $1: $(cat cmp.txt)"
        failures=$((failures + 1))
    fi
}

scene() { # scene NAME [volume file] then extra lines on stdin
    { printf '[volume]\nfile = %s\n' "$2"; cat; } >"$1"
}

mkfifo fifo d/fifo.raw
small="--set render.width=32 --set render.height=32"

# 1. special files: refused at once, naming what they are
expect fail "FIFO" -- "$voxlum" info fifo
expect fail "FIFO" -- "$voxlum" render fifo -o a.png
expect fail "FIFO" -- "$voxlum" reference fifo -o a.pfm
expect fail "FIFO" -- "$voxlum" bench fifo --frames 1
expect fail "FIFO" -- "$voxlum" compare fifo fifo
expect fail "FIFO" -- "$voxlum" accuracy fifo --quick
expect fail "FIFO" -- "$voxlum" knobs --list --config fifo
expect fail "character device" -- "$voxlum" info /dev/zero
expect fail "directory" -- "$voxlum" info d
scene fifo.scene "$work/fifo" </dev/null
expect fail "FIFO" -- "$voxlum" render fifo.scene -o a.png
printf 'NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\ndata file: fifo.raw\n' >d/f.nhdr
expect fail "FIFO" -- "$voxlum" info d/f.nhdr

# 2. finite in, finite out
for set in "volume.spacing=1e153 1e153 1e153" "transfer.unit=1e-300" "volume.slope=1e308" \
           "transfer.points=-1e308 1 1 1 0.5; 1e308 1 1 1 0.5" "camera.azimuth=1e300" \
           "camera.fov=1e-300" "camera.pixel_size=1e300" "volume.intercept=-1e300"; do
    expect fail "is not in" -- "$voxlum" reference "$src/scenes/headsq.scene" -o r.pfm $small --set "$set"
    expect fail "is not in" -- "$voxlum" render "$src/scenes/headsq.scene" -o r.png $small --set "$set"
done
expect fail "turn the stored values" -- "$voxlum" render "$src/scenes/headsq.scene" -o r.png $small \
    --set volume.slope=1e30 --set volume.intercept=1e38
expect fail "distance .* more than" -- "$voxlum" reference "$src/scenes/headsq.scene" -o r.pfm $small \
    --set camera.projection=perspective --set camera.distance=1e15
# at the limits: accepted, finite
rm -f lim.pfm
expect 0 "" -- "$voxlum" reference "$src/scenes/headsq.scene" -o lim.pfm $small \
    --set transfer.unit=0.0009765625 --set volume.slope=1e30 --set camera.fov=0.001 \
    --set camera.projection=perspective --set "transfer.points=-1e38 1 1 1 0; 1e38 1 1 1 1"
finite_pfm lim.pfm
rm -f lim2.pfm
expect 0 "" -- "$voxlum" render "$src/scenes/headsq.scene" -o lim2.pfm $small \
    --set transfer.unit=1000000 --set camera.azimuth=1000000 --set camera.pixel_size=0.000001
finite_pfm lim2.pfm

# 5. one limit, checked on the header before any data is read, naming it
printf 'NRRD0004\ntype: uchar\ndimension: 3\nsizes: 16384 16384 8\nencoding: raw\n\n' >big.nrrd
expect fail "renderer's padding" -- "$voxlum" info big.nrrd
printf 'NRRD0004\ntype: float\ndimension: 3\nsizes: 16384 16384 16384\nendian: little\nencoding: raw\n\n' >huge.nrrd
expect fail "16384|voxels" -- "$voxlum" info huge.nrrd
expect fail "shells composites front to back only" -- "$voxlum" render "$src/scenes/headsq.scene" \
    -o s.png --set render.algorithm=shells --set render.order=back-to-front

# 4. data files beside the header only
printf 'NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\ndata file: ../../../../../../etc/passwd\n' >d/inner/p.nhdr
expect fail "leaves the header's folder" -- "$voxlum" info d/inner/p.nhdr
printf 'NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\ndata file: /etc/passwd\n' >d/inner/a.nhdr
expect fail "absolute path" -- "$voxlum" info d/inner/a.nhdr
expect fail "expected 64 bytes" -- "$voxlum" info d/inner/a.nhdr --data-files anywhere

# 6. messages safe to print
printf 'NRRD0004\ntype: \033]0;owned\007\033[2J\n' >esc.nrrd
expect fail 'x1b' -- "$voxlum" info esc.nrrd
scene esc.scene "$head" <<<$'[camera]\nazimuth = \033[31mred'
expect fail 'x1b' -- "$voxlum" render esc.scene -o e.png

# 7. hints where the fix is known
printf 'NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\nspace directions: (1,0,0) (0,1,0) (0,0,1)\n\n' >sd.nrrd
head -c 32 /dev/zero >>sd.nrrd
expect fail "space dimension line before it" -- "$voxlum" info sd.nrrd

# 3. knob files past their limits
printf '[knobs]\nknob.0 = azimuth_deg\nknob.0.step = 1e308\n' >k.conf
expect fail "step" -- "$voxlum" knobs --list --config k.conf
printf '[knobs]\nknob.0 = azimuth_deg\nknob.0.accel = 1e308\n' >k2.conf
expect fail "accel" -- "$voxlum" knobs --list --config k2.conf

# silent black frames are not silent
expect 0 "every pixel is the background" -- "$voxlum" render "$src/scenes/headsq.scene" -o b.png \
    $small --set "transfer.points=5000 1 1 1 0; 6000 1 1 1 1"

echo "$cases hostile cases, $failures failure(s)"
[ $failures -eq 0 ]
