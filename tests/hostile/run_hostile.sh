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
# nrrd NAME LINES...: a NRRD header of the given lines after the magic
nrrd() { local f=$1; shift; { echo NRRD0004; printf '%s\n' "$@"; } >"$f"; }
u444=("type: uchar" "dimension: 3" "sizes: 4 4 4")
nrrd h1.nrrd "type: uchar" "dimension: 3" "sizes: 4 4" "encoding: raw" ""
expect fail "sizes: expected 3 values, found 2 \(one size per axis.*or dimension: 2" -- "$voxlum" info h1.nrrd
nrrd h2.nrrd "type: flaot" "dimension: 3"
expect fail "unknown type 'flaot' \(did you mean 'float'\?\)" -- "$voxlum" info h2.nrrd
nrrd h3.nrrd "type: unsinged short" "dimension: 3"
expect fail "did you mean 'unsigned short'\?" -- "$voxlum" info h3.nrrd
nrrd h4.nrrd "${u444[@]}" "encoding: gzp"
expect fail "unknown encoding 'gzp' \(did you mean 'gzip'\?\)" -- "$voxlum" info h4.nrrd
nrrd h5.nrrd "${u444[@]}" "encoding: zlib"
expect fail "did you mean 'gzip'\?" -- "$voxlum" info h5.nrrd
nrrd h6.nrrd "type: float" "dimension: 3" "sizes: 4 4 4" "endian: little" "encoding: raw" ""
head -c 128 /dev/zero >>h6.nrrd # int16 samples under a float header
expect fail "expected 256 bytes of data, found 128 \(the file holds 2 bytes per voxel, the header says 4: type short or ushort\?\)" -- "$voxlum" info h6.nrrd
nrrd h7.nhdr "${u444[@]}" "encoding: raw" "data file: h7.raw"
head -c 80 /dev/zero >h7.raw # a 16-byte header before the samples
expect fail "expected 64 bytes of data, found 80 \(16 bytes more than sizes and type need: bytes before the data that byte skip should count\?" -- "$voxlum" info h7.nhdr
head -c 32 /dev/zero >h8.raw
nrrd h8.nhdr "${u444[@]}" "encoding: raw" "data file: h8.raw"
expect fail "found 32 \(the file holds 2 whole slices of 4 x 4, the header says 4: sizes 4 4 2\?\)" -- "$voxlum" info h8.nhdr
nrrd h9.nhdr "${u444[@]}" "encoding: raw" "byte skip: -1" "data file: h8.raw"
expect fail "byte skip -1 takes the last 64 bytes as the data, but the file holds only 32" -- "$voxlum" info h9.nhdr
nrrd h10.nrrd "${u444[@]}" "encoding: gzip" "byte skip: -1" ""
expect fail "byte skip: -1 is only valid with raw encoding \(with gzip data, byte skip counts bytes of the decompressed data" -- "$voxlum" info h10.nrrd
head -c 32 /dev/zero | gzip >h11.raw.gz
nrrd h11.nhdr "${u444[@]}" "encoding: gzip" "data file: h11.raw.gz"
expect fail "gzip data ends after 32 of 64 bytes \(the file holds 2 whole slices" -- "$voxlum" info h11.nhdr
nrrd h12.nrrd "type: short" "dimension: 3" "sizes: 4 4 4" "encoding: raw" ""
expect fail "missing field 'endian' .*add 'endian: little'" -- "$voxlum" info h12.nrrd
nrrd h13.nrrd "${u444[@]}" "kinds: domain domain" "encoding: raw" ""
expect fail "kinds: expected 3 values, found 2 \(one per axis, e.g. 'kinds: domain domain domain'" -- "$voxlum" info h13.nrrd
nrrd h14.nrrd "${u444[@]}" "centerings: cell cell cell cell" "encoding: raw" ""
expect fail "centers: expected 3 values, found 4" -- "$voxlum" info h14.nrrd
nrrd h15.nrrd "${u444[@]}" "encoding: raw" "byte skip: -2" ""
expect fail "byte skip: '-2' is not -1 or a byte count \(the bytes to skip" -- "$voxlum" info h15.nrrd
# MetaImage
mha() { local f=$1; shift; printf '%s\n' "ObjectType = Image" "NDims = 3" "$@" >"$f"; }
mha m1.mha "DimSize = 4 4 4" "ElementType = MET_SHROT" "ElementDataFile = LOCAL"
expect fail "unknown type 'MET_SHROT' \(did you mean MET_SHORT\?\)" -- "$voxlum" info m1.mha
mha m2.mha "DimSize = 4 4 4" "ElementType = MET_FLOAT" "ElementDataFile = LOCAL"
head -c 128 /dev/zero >>m2.mha
expect fail "expected 256 bytes of data, found 128 \(the file holds 2 bytes per voxel, the header says 4: ElementType MET_SHORT or MET_USHORT\?\)" -- "$voxlum" info m2.mha
mha m3.mha "DimSize = 4 4 4" "ElementType = MET_UCHAR" "ElementDataFile = LOCAL"
head -c 96 /dev/zero >>m3.mha
expect fail "expected 64 bytes of data, found 96 \(the file holds 6 whole slices of 4 x 4, the header says 4: DimSize 4 4 6\?\)" -- "$voxlum" info m3.mha
mha m4.mha "DimSize = 4 4" "ElementType = MET_UCHAR" "ElementDataFile = LOCAL"
expect fail "DimSize: expected 3 numbers \(NDims = 3\)" -- "$voxlum" info m4.mha
mha m5.mha "DimSize = 4 4 4" "CompressedData = gzip" "ElementType = MET_UCHAR" "ElementDataFile = LOCAL"
expect fail "CompressedData = True for zlib or gzip data" -- "$voxlum" info m5.mha
mha m6.mhd "DimSize = 4 4 4" "HeaderSize = -1" "ElementType = MET_UCHAR" "ElementDataFile = h8.raw"
expect fail "HeaderSize = -1 takes the last 64 bytes as the data, but the file holds only 32" -- "$voxlum" info m6.mhd
mha m7.mhd "DimSize = 4 4 4" "ElementType = MET_UCHAR" "ElementDataFile = h7.raw"
expect fail "16 bytes more than DimSize and ElementType need: bytes before the data that HeaderSize should count\?" -- "$voxlum" info m7.mhd
head -c 64 /dev/zero | gzip >m8.gz
mha m8.mhd "DimSize = 4 4 4" "CompressedData = True" "ElementType = MET_SHORT" "ElementDataFile = m8.gz"
expect fail "compressed data hold 64 bytes, expected 128 \(the file holds 1 byte per voxel, the header says 2: ElementType MET_UCHAR or MET_CHAR\?\)" -- "$voxlum" info m8.mhd
# raw volumes described by the scene
head -c 64 /dev/zero >r1.raw
printf '[volume]\nfile = r1.raw\ndims = 4 4 4\ntype = float32\nendian = little\n' >r1.scene
expect fail "found 64 \(the file holds 1 byte per voxel, the header says 4: \[volume\] type uint8 or int8\?\)" -- "$voxlum" render r1.scene -o r1.png
# NIfTI: fuel (64 x 33 x 32 uint8) cut after 10 of its 32 slices
gzip -dc "$src/tests/data/formats/fuel.nii.gz" | head -c $((352 + 64 * 33 * 10)) >n1.nii
expect fail "n1.nii holds 21120 bytes after vox_offset 352, the header's dim and datatype need 67584 \(the file holds 10 whole slices of 64 x 33, the header says 32: dim 64 33 10\?\)" -- "$voxlum" info n1.nii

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
