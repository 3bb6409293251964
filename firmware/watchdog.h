/* The service manager's readiness and watchdog notifications (systemd's sd_notify). */
#ifndef VL_WATCHDOG_H
#define VL_WATCHDOG_H

#include <stdint.h>

/*
 * Under systemd (packaging/voxlum-kiosk.service: Type=notify, WatchdogSec=) the kiosk says
 * when it is ready, keeps saying it is alive, and says when it stops. A loop that hangs
 * stops pinging and the service manager kills and restarts it. Not started by systemd, or
 * built without libsystemd (VL_HAVE_LIBSYSTEMD unset), every call does nothing and the
 * period is 0, so the loop needs no conditions of its own.
 */

/* READY=1 (the display is open and the first frame is on its way). Returns the period at
 * which the loop must call vl_watchdog_ping, in microseconds: half of the unit's
 * WatchdogSec, so one late ping is not yet fatal; 0 when no watchdog is armed. */
uint64_t vl_watchdog_ready(void);

/* WATCHDOG=1: the loop is alive. Call it from the loop itself (a timer on its poll set
 * with the period above), never from a thread of its own, or a hung loop goes unseen. */
void vl_watchdog_ping(void);

/* STOPPING=1, on the clean exit path (SIGTERM), before the display is closed. */
void vl_watchdog_stopping(void);

/* 1 when this build talks to systemd (linked with libsystemd), else 0. */
int vl_watchdog_supported(void);

#endif
