/* firmware/watchdog.c against a notification socket of our own, the way systemd gives one
 * to a Type=notify service (NOTIFY_SOCKET, WATCHDOG_USEC, WATCHDOG_PID). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/un.h>
#include <unistd.h>
#include "watchdog.h"

static int failures;
#define CHECK(c, ...)                                                                              \
    do {                                                                                           \
        if (!(c)) {                                                                                \
            fprintf(stderr, "test_watchdog: line %d: ", __LINE__);                                 \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fprintf(stderr, "\n");                                                                 \
            failures++;                                                                            \
        }                                                                                          \
    } while (0)

/* The next datagram on fd, or "" when none came (the socket has a receive timeout). */
static const char *next_message(int fd)
{
    static char buf[256];
    ssize_t n = recv(fd, buf, sizeof buf - 1, 0);
    buf[n > 0 ? n : 0] = 0;
    return buf;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_watchdog WORK_DIR\n");
        return 2;
    }
    struct sockaddr_un sa = {.sun_family = AF_UNIX};
    if ((size_t)snprintf(sa.sun_path, sizeof sa.sun_path, "%s/notify.sock", argv[1]) >=
        sizeof sa.sun_path) {
        fprintf(stderr, "test_watchdog: work directory path too long\n");
        return 2;
    }
    unlink(sa.sun_path);
    int fd = socket(AF_UNIX, SOCK_DGRAM, 0);
    struct timeval tv = {.tv_sec = 2};
    if (fd < 0 || bind(fd, (struct sockaddr *)&sa, sizeof sa) ||
        setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv)) {
        perror("test_watchdog: notification socket");
        return 2;
    }
    char pid[32];
    snprintf(pid, sizeof pid, "%ld", (long)getpid());
    setenv("NOTIFY_SOCKET", sa.sun_path, 1);
    setenv("WATCHDOG_USEC", "4000000", 1);
    setenv("WATCHDOG_PID", pid, 1);

    if (!vl_watchdog_supported()) {
        /* built without libsystemd: nothing may be sent, no watchdog period given */
        CHECK(vl_watchdog_ready() == 0, "ready() gave a period without libsystemd");
        vl_watchdog_ping();
        vl_watchdog_stopping();
        tv.tv_sec = 0;
        tv.tv_usec = 200000;
        setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
        CHECK(!*next_message(fd), "a message was sent without libsystemd");
    } else {
        /* half of WatchdogSec=4s, so that one late ping does not yet count */
        uint64_t period = vl_watchdog_ready();
        CHECK(period == 2000000, "period %llu us, expected 2000000", (unsigned long long)period);
        const char *m = next_message(fd);
        CHECK(!strcmp(m, "READY=1"), "ready sent '%s'", m);
        vl_watchdog_ping();
        m = next_message(fd);
        CHECK(!strcmp(m, "WATCHDOG=1"), "ping sent '%s'", m);
        vl_watchdog_stopping();
        m = next_message(fd);
        CHECK(!strcmp(m, "STOPPING=1"), "stopping sent '%s'", m);
        /* the watchdog armed for another process (a parent's) is not ours */
        setenv("WATCHDOG_PID", "1", 1);
        CHECK(vl_watchdog_ready() == 0, "a watchdog for pid 1 was taken as ours");
        (void)next_message(fd);
        /* no watchdog at all: ready still notifies, period 0 */
        unsetenv("WATCHDOG_USEC");
        unsetenv("WATCHDOG_PID");
        CHECK(vl_watchdog_ready() == 0, "a period without WATCHDOG_USEC");
        m = next_message(fd);
        CHECK(!strcmp(m, "READY=1"), "ready without watchdog sent '%s'", m);
    }
    close(fd);
    unlink(sa.sun_path);
    if (failures)
        return 1;
    printf("test_watchdog: ok (%s)\n", vl_watchdog_supported() ? "libsystemd" : "no libsystemd");
    return 0;
}
