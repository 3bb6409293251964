#!/bin/sh
# The shipped unit's watchdog under a real systemd: systemd (this machine's, copied in by
# build-initramfs.sh) runs as PID 1 of a new PID namespace, as a container manager, and
# starts voxlum-kiosk.service as the package ships it (Type=notify, the hardening, user
# voxlum), on bochs-drm with a file source. What differs from a board: the environment
# file names a board file and a scene of this guest, and a drop-in sends the kiosk's
# output to a file (there is no journald). WatchdogSec is the shipped one (10 s: a
# shorter one gives false restarts when TCG runs slowly on a loaded host). The case waits for the kiosk to be active (READY=1), hangs it (SIGSTOP:
# its loop no longer pings) and checks that systemd kills it for the watchdog and starts
# a new one (new MainPID, NRestarts + 1, active again); then that a SIGTERM ends it
# cleanly: inactive, result success, not failed, no restart.
CASE=watchdog_restart
. /lib/vl/devices.sh
U=voxlum-kiosk.service
WD_S=10       # the unit's WatchdogSec: the kiosk pings every WD_S/2 s
D=/tmp/watchdog_restart; mkdir -p $D
SDLOG=$D/systemd.log   # its log (to the kernel's ring, --log-target=kmsg)

# systemctl from inside systemd's namespaces: from outside, the peer of its private socket
# has no PID in its namespace and is refused as unprivileged
SDPID=
sd() { nsenter -t "$SDPID" -m -p -- systemctl --no-pager "$@"; }
prop() { sd show -p "$1" --value $U; }
# until PROPERTY has VALUE, at most SECONDS seconds (every half second: each systemctl
# is costly under TCG and takes CPU from the kiosk)
wait_prop() {
  i=0; while [ "$(prop "$1")" != "$2" ] && [ $i -lt $(($3 * 2)) ]; do sleep 0.5; i=$((i + 1)); done
  [ "$(prop "$1")" = "$2" ]
}
eq() { [ "$1" = "$2" ] || { log "got '$1', expected '$2'"; return 1; }; }
# a line of the kiosk's /proc status, seen from outside the namespace
kiosk_has() { p=$(pidof voxlum-kiosk) && [ -n "$p" ] && grep -Eq "$1" /proc/$p/status; }

check "the unit is the packaged one, Type=notify" grep -qx 'Type=notify' /lib/systemd/system/$U
check "with WatchdogSec=${WD_S}s" grep -qx "WatchdogSec=${WD_S}s" /lib/systemd/system/$U
check "bochs-drm loaded" display_setup

# ---- the board's user, groups and files, as the package and its udev rules make them ----
# (the udev rules give group video the display nodes; display_setup did the same)
echo 'voxlum:x:990:990:voxlum kiosk:/var/lib/voxlum:/usr/sbin/nologin' >> /etc/passwd
printf 'voxlum:x:990:\ninput:x:105:\ngpio:x:991:\ntty:x:5:\n' >> /etc/group
grep -q '^video:' /etc/group || echo 'video:x:44:' >> /etc/group
printf 'passwd: files\ngroup: files\nshadow: files\n' > /etc/nsswitch.conf
mkdir -p /usr/bin /usr/sbin /etc/voxlum /etc/default /var/lib /etc/systemd/system/$U.d
[ -e /var/run ] || ln -s /run /var/run
ln -sf /bin/voxlum-kiosk /usr/bin/voxlum-kiosk
cat > /etc/voxlum/device-vm.conf <<'EOF'
[board]
name = device-vm
[display]
device = drm:/dev/dri/card0
fit = integer
render_width = 160
render_height = 120
[render]
tile = 32
threads = 1
format = xrgb8888
[kiosk]
overlay = off
[source]
device = file:/data/neghip_66x66x66_uint8.nhdr@5
EOF
printf '[volume]\nfile = /data/neghip_66x66x66_uint8.nhdr\n[transfer]\nunit = 1\n' > /etc/voxlum/vm.scene
printf 'point = 0 0 0 0 0\npoint = 255 1 1 1 0.8\n[camera]\nazimuth = 30\n' >> /etc/voxlum/vm.scene
printf 'VOXLUM_BOARD=/etc/voxlum/device-vm.conf\nVOXLUM_SCENE=/etc/voxlum/vm.scene\nVOXLUM_ARGS=\n' \
  > /etc/default/voxlum-kiosk
# (no journald in the guest: the kiosk's output goes to a file instead)
printf '[Service]\nStandardOutput=append:%s\nStandardError=inherit\n' $D/kiosk.log \
  > /etc/systemd/system/$U.d/device-vm.conf

# ---- the smallest unit set the service's default dependencies need ----
for t in sysinit basic shutdown multi-user vl-guest; do
  printf '[Unit]\nDescription=%s\n' $t > /etc/systemd/system/$t.target
done
printf '[Unit]\nDescription=System Slice\n' > /etc/systemd/system/system.slice

# ---- systemd as PID 1 of its own PID namespace, in a cgroup of its own ----
mkdir -p /sys/fs/cgroup
grep -q ' /sys/fs/cgroup cgroup2 ' /proc/mounts || mount -t cgroup2 cgroup2 /sys/fs/cgroup
mkdir -p /sys/fs/cgroup/vl-systemd
setsid sh -c "echo \$\$ > /sys/fs/cgroup/vl-systemd/cgroup.procs && exec env -i container=vl-devices \
  PATH=/usr/bin:/bin:/usr/sbin:/sbin unshare -p -f --mount-proc /lib/systemd/systemd \
  --log-target=kmsg --log-level=info --unit=vl-guest.target" > $D/systemd.out 2>&1 < /dev/null &
SDWRAP=$!
i=0; while [ -z "$SDPID" ] && [ $i -lt 100 ]; do SDPID=$(pidof systemd); sleep 0.1; i=$((i + 1)); done
i=0; while [ -n "$SDPID" ] && [ $i -lt 300 ]; do
  case $(sd is-system-running 2>/dev/null) in running|degraded) break ;; esac
  kill -0 $SDWRAP 2>/dev/null || break
  sleep 0.1; i=$((i + 1))
done
state=$(sd is-system-running 2>&1)
log "systemd: $state after $i tenths of a second"
check "systemd runs as PID 1 of the namespace (is-system-running: $state)" \
  sh -c "echo '$state' | grep -Eq '^(running|degraded)$'"

if sd start $U; then
  check "the kiosk is active (it said READY=1)" wait_prop ActiveState active 60
  pid1=$(prop MainPID) n1=$(prop NRestarts)
  log "first kiosk: MainPID $pid1, NRestarts $n1"
  check "runs as user voxlum (uid 990)" kiosk_has '^Uid:[[:space:]]+990[[:space:]]'
  check "no new privileges" kiosk_has '^NoNewPrivs:[[:space:]]+1'
  check "a seccomp filter" kiosk_has '^Seccomp:[[:space:]]+2'
  check "the watchdog is armed (WatchdogUSec)" eq "$(prop WatchdogUSec)" "${WD_S}s"
  # more than a watchdog period while it runs normally: pings keep it alive
  sleep $((WD_S + 2))
  check "pinging, the kiosk is not restarted ($(prop NRestarts))" eq "$(prop NRestarts)" "$n1"
  check "same MainPID while pinging" eq "$(prop MainPID)" "$pid1"

  # ---- hung: SIGSTOP, no more pings ----
  sd kill --kill-who=main -s SIGSTOP $U
  check "systemd restarts the hung kiosk (NRestarts $n1 -> $((n1 + 1)))" \
    wait_prop NRestarts $((n1 + 1)) $((WD_S + 30))
  check "the new kiosk is active" wait_prop ActiveState active 60
  pid2=$(prop MainPID)
  log "second kiosk: MainPID $pid2, NRestarts $(prop NRestarts)"
  check "a new MainPID ($pid1 -> $pid2)" sh -c "[ -n '$pid2' ] && [ '$pid2' != 0 ] && [ '$pid2' != '$pid1' ]"
  dmesg | grep -E 'systemd\[1\]|voxlum' > $SDLOG
  check "systemd logged the watchdog timeout" grep -q "$U: Watchdog timeout" $SDLOG
  check "and the result 'watchdog'" grep -q "$U: Failed with result 'watchdog'" $SDLOG

  # ---- a clean stop: SIGTERM, exit 0, no failure, no restart ----
  sd kill --kill-who=main -s SIGTERM $U
  check "after SIGTERM the kiosk is inactive" wait_prop ActiveState inactive 15
  sleep 3   # longer than RestartSec=2: a restart would have begun
  check "still inactive, not restarted" eq "$(prop ActiveState)" inactive
  check "result success" eq "$(prop Result)" success
  check "exit status 0" eq "$(prop ExecMainStatus)" 0
  check "not failed (is-failed: inactive)" eq "$(sd is-failed $U)" inactive
  # (systemd sets NRestarts back to 0 once the unit is dead: its log says what happened)
  dmesg | grep -E 'systemd\[1\]|voxlum' > $SDLOG
  check "systemd logged a successful end" grep -q "$U: Deactivated successfully" $SDLOG
  check "one restart in all, the watchdog's" eq "$(grep -c "$U: Scheduled restart job" $SDLOG)" 1
else
  fail "systemctl start $U"
fi
sd status $U 2>&1 | head -20
sd exit 0 2>/dev/null
i=0; while kill -0 $SDWRAP 2>/dev/null && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
# (SIGKILL to a namespace's PID 1 ends every process in it)
[ -n "$SDPID" ] && kill -9 "$SDPID" 2>/dev/null
kill -9 $SDWRAP 2>/dev/null
dmesg | grep -E 'systemd\[1\]|voxlum' > $SDLOG
cat $D/systemd.out $D/kiosk.log; tail -40 $SDLOG
vl_result
