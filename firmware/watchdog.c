/* sd_notify readiness and watchdog pings, or nothing when built without libsystemd. */
#include <stddef.h>
#include "watchdog.h"

#ifdef VL_HAVE_LIBSYSTEMD
#include <systemd/sd-daemon.h>

uint64_t vl_watchdog_ready(void)
{
    sd_notify(0, "READY=1");
    uint64_t usec = 0;
    /* > 0: WatchdogSec is set for this process (WATCHDOG_PID matches or is unset) */
    if (sd_watchdog_enabled(0, &usec) <= 0)
        return 0;
    return usec / 2 ? usec / 2 : 1;
}

void vl_watchdog_ping(void)
{
    sd_notify(0, "WATCHDOG=1");
}

void vl_watchdog_stopping(void)
{
    sd_notify(0, "STOPPING=1");
}

int vl_watchdog_supported(void)
{
    return 1;
}

#else

uint64_t vl_watchdog_ready(void)
{
    return 0;
}

void vl_watchdog_ping(void)
{
}

void vl_watchdog_stopping(void)
{
}

int vl_watchdog_supported(void)
{
    return 0;
}

#endif
