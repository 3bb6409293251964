# The capture device disappears mid-stream and comes back: vivid is unbound (what an
# unplug looks like to the driver), unloaded and loaded again while voxlum captures.
# voxlum must say once that it lost the device, keep going, reopen with back-off, say
# so, and capture the whole volume again afterwards, byte for byte.
# (A plain rmmod is refused while voxlum and the producer hold the device open: the
# open file pins the module. The case shows that, then unbinds first.)
CASE=v4l2_reload
. /lib/vl/devices.sh
if ! vivid_loop_load; then fail "vivid (loopback instance) did not load"; vl_result; exit 0; fi
gen_volume reload 64 48 32 uint8
voxlum capture --device $CAP --dims 64,48,32 --format GREY --index marker $VIVID_LOOP_CAPTURE \
  --complete-after-reopen --timeout-s 120 -o /tmp/reload-out.nhdr > /tmp/reload.cap 2> /tmp/reload.caperr &
cpid=$!
wait_line /tmp/reload.caperr streaming 100 || fail "capture did not start"
voxlum-produce --device $OUT --output HDMI --rate 10 --loops 0 /tmp/reload.nhdr 2> /tmp/reload.prod1 &
ppid=$!
sleep 4
log "unloading vivid mid-stream"
if rmmod vivid 2> /tmp/rmmod.err; then
  log "rmmod vivid succeeded with the device open"
else
  log "rmmod vivid refused while the device is open: $(cat /tmp/rmmod.err)"
  check "unbind vivid (the device disappears)" sh -c 'echo vivid.0 > /sys/bus/platform/drivers/vivid/unbind'
  i=0; while kill -0 $ppid 2>/dev/null && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
  kill $ppid 2>/dev/null
  wait $ppid
  i=0; until rmmod vivid 2>/dev/null || [ $i -ge 50 ]; do sleep 0.1; i=$((i + 1)); done
  check "vivid unloaded" sh -c '! grep -q "^vivid " /proc/modules'
fi
sleep 1
check "vivid loaded again" modprobe vivid $VIVID_LOOP_ARGS
waitfor /dev/video1 50
voxlum-produce --device $OUT --output HDMI --rate 10 --loops 0 /tmp/reload.nhdr 2> /tmp/reload.prod2 &
ppid=$!
wait $cpid; crc=$?
kill $ppid 2>/dev/null; wait $ppid
cat /tmp/reload.prod1 /tmp/reload.prod2 /tmp/reload.caperr /tmp/reload.cap
check "capture finished: whole volume again after the reopen (exit $crc)" [ $crc = 0 ]
check "the loss is logged exactly once" [ "$(grep -c ' lost ' /tmp/reload.caperr)" = 1 ]
check "the reopen is logged exactly once" [ "$(grep -c ' reopened after ' /tmp/reload.caperr)" = 1 ]
check "one loss, one reopen counted" [ "$(kv /tmp/reload.cap losses)/$(kv /tmp/reload.cap reopens)" = 1/1 ]
check "slices captured after the reopen" [ "$(kv /tmp/reload.cap since_reopen)" -ge 32 ]
check "the assembled volume equals the original byte for byte" cmp /tmp/reload-out.raw /tmp/reload.raw
check "no corrupt frames" [ "$(kv /tmp/reload.cap corrupt)" = 0 ]
log "figures: $(grep '^VL-CAPTURE' /tmp/reload.cap)"
vl_result
