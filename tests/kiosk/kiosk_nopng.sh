#!/bin/sh
# voxlum-kiosk built with VL_KIOSK_PNG=OFF: no libpng among the libraries it needs, its
# file: display writes PPM equal byte for byte to `voxlum render`, and a .png pattern is
# refused with one line saying what to do.
# usage: kiosk_nopng.sh VOXLUM_KIOSK VOXLUM SOURCE_DIR TMP_DIR
set -u
KIOSK=$1 VOXLUM=$2 SRC=$3 D=$4
rm -rf "$D"; mkdir -p "$D" || exit 1
fails=0
check() { what=$1; shift; if "$@"; then echo "ok   $what"; else echo "FAIL $what"; fails=$((fails + 1)); fi; }
cd "$SRC" || exit 1

readelf -d "$KIOSK" > "$D/dynamic" || { echo "FAIL readelf"; exit 1; }
grep NEEDED "$D/dynamic"
check "some shared libraries are listed (the check can see them)" grep -q 'NEEDED.*libc\.so' "$D/dynamic"
check "libpng is not among them" sh -c "! grep -qi 'NEEDED.*libpng' '$D/dynamic'"

# an empty event script: the simulation's clock, which runs until every slice is shown
: > "$D/none.events"
"$KIOSK" scenes/headsq.scene --display "file:$D/last.ppm" --overlay off --events "$D/none.events" \
    --threads 1 > "$D/run.out" 2> "$D/run.err"
check "the kiosk runs to its frame" test $? -eq 0 -a -s "$D/last.ppm"
"$VOXLUM" render scenes/headsq.scene -o "$D/render.ppm" --threads 1 > /dev/null
check "its PPM is voxlum render's" "$VOXLUM" compare "$D/last.ppm" "$D/render.ppm" --max-abs 0

"$KIOSK" scenes/headsq.scene --display "file:$D/last.png" --frames 1 > /dev/null 2> "$D/png.err"
rc=$?
cat "$D/png.err"
check "a .png pattern is refused" test "$rc" -ne 0
check "in one line naming the option" sh -c "[ \$(wc -l < '$D/png.err') -eq 1 ] && grep -q 'PNG needs a build with libpng (cmake -DVL_KIOSK_PNG=ON)' '$D/png.err'"
check "and writes no file" test ! -e "$D/last.png"

echo "$fails failure(s)"
[ "$fails" -eq 0 ]
