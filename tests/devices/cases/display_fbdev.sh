#!/bin/sh
# The fbdev display on bochs-drm's fbdev emulation, as a non-root user of the video group:
# a 190x140 frame letterboxed (a non-integer scale) on the frame buffer's screen, the rest
# black. qemu's screendump must equal the expected picture pixel for pixel, with the
# console in graphics mode while it is up.
CASE=display_fbdev
. /lib/vl/devices.sh
check "bochs-drm loaded, nodes for group video" display_setup
setsid sh -c "exec vl_devtest_display_play draw fbdev:/dev/fb0 190x140 letterbox \
  --as $DISPLAY_USER < /dev/tty1 > /tmp/fb.out 2>&1" &
pid=$!
if wait_line /tmp/fb.out 'VL-DISPLAY ready' 200; then
  cat /tmp/fb.out
  check "the console is in graphics mode" sh -c '[ "$(vl_devtest_display_play kdmode /dev/tty1)" = graphics ]'
  sleep 0.3   # the fbdev emulation copies its shadow buffer to the screen ~50 ms later
  check "the screen shows the frames as expected" screen_check fbdev 190x140 letterbox
  kill -TERM "$(sed -n 's/^VL-DISPLAY ready pid=//p' /tmp/fb.out)"
  wait $pid
  check "the helper exits 0 after SIGTERM" [ $? = 0 ]
  check "the console is in text mode again" sh -c '[ "$(vl_devtest_display_play kdmode /dev/tty1)" = text ]'
else
  cat /tmp/fb.out; kill $pid 2>/dev/null; fail "the fbdev display did not draw its frames"
fi
vl_result
