# GREY loopback through vivid: voxlum-produce writes a volume slice by slice into vivid's
# output, voxlum captures it (marker index mode); the assembled volume must equal the
# original byte for byte with no drops at VL_LOOP_RATE slices/s (default 5).
CASE=v4l2_loopback_grey
. /lib/vl/devices.sh
RATE=${VL_LOOP_RATE:-5}
if ! vivid_loop_load; then fail "vivid (loopback instance) did not load"; vl_result; exit 0; fi

# a real data set (VolVis neghip, 66^3 uint8), then random data nobody has seen
if [ -f /data/neghip_66x66x66_uint8.nhdr ]; then
  loopback_case GREY /data/neghip_66x66x66_uint8.nhdr /data/neghip_66x66x66_uint8.raw 66 66 66 $RATE
else
  fail "no /data/neghip_66x66x66_uint8.nhdr (shared volumes not copied into the guest)"
fi
gen_volume rand8 80 50 40 uint8
loopback_case GREY /tmp/rand8.nhdr /tmp/rand8.raw 80 50 40 $RATE

# how fast can the producer go before slices are lost (the output runs at 60 frames/s)
gen_volume sweep8 64 32 60 uint8
rate_sweep GREY /tmp/sweep8.nhdr /tmp/sweep8.raw 64 32 60 ${VL_SWEEP_RATES:-10 20 30 40 60}
vl_result
