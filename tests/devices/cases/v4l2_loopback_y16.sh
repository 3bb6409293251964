# Y16 (and Y12) loopback through vivid, as v4l2_loopback_grey but 16-bit: the CT head
# (12-bit values in uint16) in Y16 and Y12, and random full-range uint16 data in Y16.
CASE=v4l2_loopback_y16
. /lib/vl/devices.sh
RATE=${VL_LOOP_RATE:-5}
if ! vivid_loop_load; then fail "vivid (loopback instance) did not load"; vl_result; exit 0; fi

if [ -f /data/headsq_64x64x93_uint16le.nhdr ]; then
  loopback_case Y16 /data/headsq_64x64x93_uint16le.nhdr /data/headsq_64x64x93_uint16le.raw 64 64 93 $RATE
  loopback_case Y12 /data/headsq_64x64x93_uint16le.nhdr /data/headsq_64x64x93_uint16le.raw 64 64 93 $RATE
else
  fail "no /data/headsq_64x64x93_uint16le.nhdr (shared volumes not copied into the guest)"
fi
gen_volume rand16 72 40 36 uint16
loopback_case Y16 /tmp/rand16.nhdr /tmp/rand16.raw 72 40 36 $RATE
vl_result
