#!/bin/sh
# The kiosk on a frame buffer, end to end: display_kiosk's run through the fbdev display
# on bochs-drm's fbdev emulation instead of DRM: `voxlum kiosk` streams a random volume
# slice by slice from a file source as a non-root user in group video, and once the last
# slice is shown qemu's screendump must equal `voxlum render` of the same scene, placed by
# the fit rule (integer scale, centred, black around), with the console in graphics mode.
CASE=display_kiosk_fbdev
. /lib/vl/devices.sh
check "bochs-drm loaded, nodes for group video" display_setup
echo 'kiosk:x:1000:1000:kiosk:/tmp:/bin/sh' >> /etc/passwd
printf 'kiosk:x:1000:\nvideo:x:44:kiosk\n' >> /etc/group
D=/tmp/display_kiosk_fbdev; mkdir -p $D; chmod 777 $D
dd if=/dev/urandom of=$D/vol.raw bs=32768 count=1 2>/dev/null
printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 32 32 32\nencoding: raw\ndata file: vol.raw\n' > $D/vol.nhdr
printf '[volume]\nfile = %s/vol.nhdr\n[transfer]\nunit = 1\npoint = 0 0 0 0 0\n' $D > $D/k.scene
printf 'point = 128 1 0.5 0.25 0.3\npoint = 255 1 1 1 0.8\n' >> $D/k.scene
printf '[camera]\nazimuth = 30\nelevation = 20\n[render]\nwidth = 160\nheight = 120\nformat = rgb888\n' >> $D/k.scene
voxlum render $D/k.scene -o $D/expected.ppm || fail "rendering the expected frame"
send_file kiosk-fbdev-expected.ppm $D/expected.ppm
setsid su -s /bin/sh kiosk -c "exec voxlum kiosk $D/k.scene --overlay off --display fbdev:/dev/fb0 \
  --source file:$D/vol.nhdr@20 < /dev/tty1 > $D/out 2> $D/err" &
if wait_line $D/err 'last slice' 300; then
  sleep 2   # the last frame rendered and copied out by the fbdev emulation
  check "the console is in graphics mode" sh -c '[ "$(vl_devtest_display_play kdmode /dev/tty1)" = graphics ]'
  check "the kiosk runs as the user" sh -c "grep -q '^Uid:.*1000' /proc/\$(pidof voxlum)/status"
  check "the screen equals voxlum render of the scene" screen_check kiosk_fbdev @kiosk-fbdev-expected.ppm integer
  kill -TERM $(pidof voxlum)
  i=0; while pidof voxlum > /dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
  check "the kiosk exits after SIGTERM" sh -c '! pidof voxlum > /dev/null'
else
  fail "the kiosk did not show every slice"
fi
cat $D/out $D/err
vl_result
