# Devices that cannot deliver what voxlum needs get a clear error that lists what they
# offer (never a crash, never a silent wrong picture):
#  - vivid's touch node (/dev/v4l-touch0) offers only TD16 (touch deltas);
#  - vivid's webcam input without a scaler (ccs_cap_mode=0) offers GREY, Y10, Y12, Y16
#    only at fixed frame sizes, none of them the slice size.
CASE=v4l2_bad_format
. /lib/vl/devices.sh
rmmod vivid 2>/dev/null
if ! modprobe vivid n_devs=1 node_types=0x80001 ccs_cap_mode=0 || ! waitfor /dev/v4l-touch0 50; then
  fail "vivid with a touch node did not load"; vl_result; exit 0
fi
voxlum capture --list > /tmp/list.txt 2>&1
cat /tmp/list.txt | grep -v '^    \[' ; grep -c '^    \[' /tmp/list.txt | sed 's/^/(formats listed: /; s/$/)/'
check "--list shows the touch node and its TD16 format" grep -q "TD16" /tmp/list.txt
check "--list shows GREY as usable" grep -q "GREY .*(usable)" /tmp/list.txt

expect_refusal() {   # expect_refusal WHAT MUST-MENTION... -- voxlum capture args
  what=$1; shift; words=""
  while [ "$1" != -- ]; do words="$words $1"; shift; done; shift
  voxlum capture "$@" -o /tmp/bad.nhdr > /tmp/bad.out 2> /tmp/bad.err
  rc=$?
  cat /tmp/bad.err
  check "$what: refused with exit status 1 (got $rc)" [ $rc = 1 ]
  check "$what: says it cannot deliver" grep -q "cannot deliver" /tmp/bad.err
  for w in $words; do check "$what: lists '$w'" grep -q -- "$w" /tmp/bad.err; done
  check "$what: wrote no volume" [ ! -e /tmp/bad.raw ]
}
expect_refusal "touch node" TD16 -- --device /dev/v4l-touch0 --dims 64,64,8
expect_refusal "touch node, Y16 asked" TD16 Y16 -- --device /dev/v4l-touch0 --dims 64,64,8 --format Y16
expect_refusal "fixed sizes" GREY Y16 320x180 640x480 -- --device /dev/video0 --dims 64,64,8
expect_refusal "fixed sizes, marker rows" GREY 640x480 -- --device /dev/video0 --dims 320,180,8 --index marker
vl_result
