# Helpers for the device-test cases (busybox sh), sourced as /lib/vl/devices.sh.
# A case sets CASE=<name>, calls check/pass/fail, and ends with vl_result.

VL_FAILS=0
log() { echo "[$CASE $(cut -d' ' -f1 /proc/uptime)] $*"; }
check() {   # check "what" command...: runs it, counts a failure if it fails
  what=$1; shift
  if "$@"; then log "ok: $what"; else log "FAILED: $what"; VL_FAILS=$((VL_FAILS + 1)); fi
}
fail() { log "FAILED: $*"; VL_FAILS=$((VL_FAILS + 1)); }
vl_result() {
  if [ "$VL_FAILS" = 0 ]; then echo "VL-RESULT $CASE PASS"; else echo "VL-RESULT $CASE FAIL ($VL_FAILS checks failed)"; fi
}
waitfor() {   # waitfor PATH [tenths of a second]
  i=0; while [ ! -e "$1" ] && [ $i -lt "${2:-50}" ]; do sleep 0.1; i=$((i + 1)); done; [ -e "$1" ]
}
# wait_line FILE REGEX [tenths]: until a line matching REGEX appears in FILE
wait_line() {
  i=0; while ! grep -q "$2" "$1" 2>/dev/null && [ $i -lt "${3:-100}" ]; do sleep 0.1; i=$((i + 1)); done
  grep -q "$2" "$1" 2>/dev/null
}
# kv FILE KEY: value of KEY=value in the last VL-CAPTURE line
kv() { grep '^VL-CAPTURE' "$1" | tail -1 | tr ' ' '\n' | sed -n "s/^$2=//p"; }

# The loopback instance: vivid instance 0 with a video capture and a video output node,
# capture crop and output compose, so frames of any size up to the DV timings loop.
# Capture and output both default to the same HDMI timings (1280x720p60).
VIVID_LOOP_ARGS="n_devs=1 node_types=0x101 ccs_cap_mode=1 ccs_out_mode=2"
vivid_loop_load() {
  rmmod vivid 2>/dev/null
  modprobe vivid $VIVID_LOOP_ARGS || return 1
  waitfor /dev/video1 50 || return 1
  CAP=/dev/video0 OUT=/dev/video1
}
# Capture options that make vivid loop the output back, set on every (re)open.
VIVID_LOOP_CAPTURE="--input HDMI --ctrl loop_video=1 --ctrl osd_text_mode=2"

# A random volume the project has never seen: gen_volume NAME X Y Z uint8|uint16
gen_volume() {
  case $5 in uint16) bpp=2 ;; *) bpp=1 ;; esac
  bytes=$(( $2 * $3 * $4 * bpp ))
  dd if=/dev/urandom of=/tmp/$1.raw bs=$bytes count=1 2>/dev/null
  printf 'NRRD0004\ntype: %s\ndimension: 3\nsizes: %s %s %s\nendian: little\nencoding: raw\ndata file: %s.raw\n' \
    "$5" "$2" "$3" "$4" "$1" > /tmp/$1.nhdr
}

# loopback_run FORMAT VOLUME.nhdr X Y Z RATE: starts a marker-mode capture, produces
# VOLUME once at RATE slices/s into vivid's output, waits for the capture to finish.
# Leaves /tmp/$TAG.{raw,cap,caperr,prod} and $PRC/$CRC (exit statuses).
loopback_run() {
  fmt=$1 vol=$2 x=$3 y=$4 z=$5 rate=$6
  TAG=$(basename "$vol" .nhdr)-$fmt-$rate
  log "loopback $fmt: $vol ($x x $y x $z) at $rate slices/s"
  voxlum capture --device $CAP --dims $x,$y,$z --format $fmt --index marker $VIVID_LOOP_CAPTURE \
    --complete --timeout-s $(( z / rate + 15 )) -o /tmp/$TAG.nhdr > /tmp/$TAG.cap 2> /tmp/$TAG.caperr &
  cpid=$!
  if ! wait_line /tmp/$TAG.caperr 'streaming' 100; then
    cat /tmp/$TAG.caperr; kill $cpid 2>/dev/null; wait $cpid; PRC=1 CRC=1; return
  fi
  voxlum-produce --device $OUT --output HDMI --format $fmt --rate $rate --loops 1 "$vol" 2> /tmp/$TAG.prod
  PRC=$?
  # every slice has been sent: a capture still waiting for one has lost it
  i=0; while kill -0 $cpid 2>/dev/null && [ $i -lt 30 ]; do sleep 0.1; i=$((i + 1)); done
  kill -TERM $cpid 2>/dev/null
  wait $cpid; CRC=$?
  cat /tmp/$TAG.prod /tmp/$TAG.caperr /tmp/$TAG.cap
}

# loopback_case FORMAT VOLUME.nhdr RAW X Y Z RATE: loopback_run, then assert the
# assembled volume equals RAW byte for byte, with every slice received once, no drops.
loopback_case() {
  loopback_run "$1" "$2" "$4" "$5" "$6" "$7"
  check "$TAG: producer ran" [ $PRC = 0 ]
  check "$TAG: capture completed (exit $CRC)" [ $CRC = 0 ]
  check "$TAG: assembled volume equals the original byte for byte" cmp /tmp/$TAG.raw "$3"
  check "$TAG: no drops at $7 slices/s" [ "$(kv /tmp/$TAG.cap dropped)" = 0 ]
  check "$TAG: every slice received exactly once ($6)" [ "$(kv /tmp/$TAG.cap committed)" = "$6" ]
  log "figures $TAG: $(grep '^VL-CAPTURE' /tmp/$TAG.cap) producer: $(tail -1 /tmp/$TAG.prod)"
}

# rate_sweep FORMAT VOLUME.nhdr RAW X Y Z RATES...: informational, not gating: drops and
# exactness at each producer rate.
rate_sweep() {
  f=$1 v=$2 r=$3 sx=$4 sy=$5 sz=$6; shift 6
  for rate in "$@"; do
    loopback_run "$f" "$v" "$sx" "$sy" "$sz" "$rate" > /dev/null 2>&1
    same=no; cmp -s /tmp/$TAG.raw "$r" && same=yes
    log "[info, not gating] rate $rate slices/s: dropped=$(kv /tmp/$TAG.cap dropped) committed=$(kv /tmp/$TAG.cap committed)/$sz filled=$(kv /tmp/$TAG.cap filled) byte-exact=$same capture-exit=$CRC producer: $(tail -1 /tmp/$TAG.prod | sed 's/^voxlum-produce: //')"
  done
}

# screen_check TAG CHECK-ARGS...: has the host take qemu's screendump of what is on the
# screen now and check it (vl_devtest_display_play check SCREEN CHECK-ARGS...); true if
# its verdict, read back from the second serial port, is PASS.
screen_check() {
  tag=$1; shift
  [ -e /dev/ttyS1 ] || { log "no /dev/ttyS1: no way to ask for a screendump"; return 1; }
  # open (raw, no echo) before asking: bytes that reach a closed port are lost
  exec 3<>/dev/ttyS1
  stty raw -echo <&3
  # straight to the console: a case's own output reaches it only when the case ends
  echo "VL-SCREENDUMP $tag $*" > /dev/console
  verdict=
  read -t 120 -r verdict <&3
  exec 3<&-
  log "screendump $tag: ${verdict:-no answer from the host}"
  case "$verdict" in "VL-SCREEN $tag PASS"*) return 0 ;; esac
  return 1
}

# The display cases' screen: bochs-drm (qemu -vga std), its nodes owned by group video
# (44) as the shipped udev rules make them, and tty1 given to the user (1000) as a
# kiosk's unit gives it its console; the helper runs as that user.
DISPLAY_USER=1000:1000:44
display_setup() {
  modprobe bochs || return 1
  waitfor /dev/dri/card0 100 && waitfor /dev/fb0 100 || return 1
  for n in /dev/dri/card0 /dev/fb0; do chgrp 44 $n && chmod 660 $n || return 1; done
  chown 1000 /dev/tty1
}

# send_file NAME PATH: the file to the host (base64 on the console), for a screen_check
# argument @NAME
send_file() {
  { echo "VL-FILE-BEGIN $1"; base64 "$2"; echo "VL-FILE-END $1"; } > /dev/console
}
