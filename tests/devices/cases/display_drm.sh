#!/bin/sh
# The DRM display on bochs-drm, as a non-root user of the video group: a mode chosen by
# size (800x600), a 190x140 frame scaled x4 and centred, three frames flipped between the
# two dumb buffers (the last two flush one tile each). qemu's screendump must equal the
# expected picture pixel for pixel; the console is in graphics mode while the display is
# open and in text mode again after SIGTERM.
CASE=display_drm
. /lib/vl/devices.sh
check "bochs-drm loaded, nodes for group video" display_setup
# tty1 its controlling terminal (a session of its own), as a unit's TTYPath makes it:
# the kernel lets a process switch only that console's mode
setsid sh -c "exec vl_devtest_display_play draw drm:/dev/dri/card0 190x140 integer 800x600 \
  --as $DISPLAY_USER < /dev/tty1 > /tmp/drm.out 2>&1" &
pid=$!
if wait_line /tmp/drm.out 'VL-DISPLAY ready' 200; then
  cat /tmp/drm.out
  check "the frame is placed x4 and centred on 800x600" \
    grep -q 'uid=1000 screen=800x600 frame=190x140 place=20,20,760x560' /tmp/drm.out
  check "the console is in graphics mode" sh -c '[ "$(vl_devtest_display_play kdmode /dev/tty1)" = graphics ]'
  check "the screen shows the frames as expected" screen_check drm 190x140 integer
  kill -TERM "$(sed -n 's/^VL-DISPLAY ready pid=//p' /tmp/drm.out)"
  wait $pid
  check "the helper exits 0 after SIGTERM" [ $? = 0 ]
  check "the console is in text mode again" sh -c '[ "$(vl_devtest_display_play kdmode /dev/tty1)" = text ]'
else
  cat /tmp/drm.out; kill $pid 2>/dev/null; fail "the DRM display did not draw its frames"
fi
# an absent connector and mode are errors naming what there is
vl_devtest_display_play draw drm:/dev/dri/card0 190x140 integer 1234x567 --as $DISPLAY_USER \
  > /tmp/drm-bad.out 2>&1
check "an absent mode is refused" [ $? = 1 ]
cat /tmp/drm-bad.out
check "naming the mode and the modes there are" grep -q 'no mode 1234x567 (it has: .*800x600' /tmp/drm-bad.out
vl_result
