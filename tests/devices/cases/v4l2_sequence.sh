# The default frame-to-slice mapping on a plain camera (vivid's webcam test pattern):
# frame k fills z = k mod depth, and every sequence number the driver skips is counted
# as a dropped slice.
CASE=v4l2_sequence
. /lib/vl/devices.sh
rmmod vivid 2>/dev/null
if ! modprobe vivid n_devs=1 node_types=0x1 ccs_cap_mode=0 || ! waitfor /dev/video0 50; then
  fail "vivid did not load"; vl_result; exit 0
fi
voxlum capture --device /dev/video0 --dims 320,180,8 --format GREY --frames 40 --timeout-s 60 \
  -o /tmp/seq.nhdr > /tmp/seq.cap 2> /tmp/seq.caperr
rc=$?
cat /tmp/seq.caperr /tmp/seq.cap
check "capture of 40 slices finished (exit $rc)" [ $rc = 0 ]
check "every z filled" [ "$(kv /tmp/seq.cap filled)" = 8/8 ]
check "at least 40 slices in the volume" [ "$(kv /tmp/seq.cap committed)" -ge 40 ]
check "dropped slices = sequence numbers the driver skipped" \
  [ "$(kv /tmp/seq.cap gap)" = "$(kv /tmp/seq.cap seq_gaps)" ]
check "nothing else dropped" [ "$(kv /tmp/seq.cap dropped)" = "$(kv /tmp/seq.cap gap)" ]
check "a 320x180x8 volume written" [ "$(wc -c < /tmp/seq.raw)" = 460800 ]
vl_result
