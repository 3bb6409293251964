/* The console in graphics mode (KD_GRAPHICS) while a screen driver draws, so that the
 * kernel's text console and its cursor do not draw over the picture; text mode again at
 * close, or from a signal handler through vl_display_console_restore. */
#define _DEFAULT_SOURCE
#include <fcntl.h>
#include <linux/kd.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <unistd.h>
#include "display_driver.h"

/* One console per process, shared by every open screen display (counted). The fd and the
 * mode to restore are read by a signal handler: sig_atomic_t, set before they are used. */
static volatile sig_atomic_t console_fd = -1;
static volatile sig_atomic_t console_mode = KD_TEXT;
static int console_users;

/* The console's fd in text mode: stdin when it is a virtual terminal (KDGETMODE works
 * only there), else the foreground one; -1 when there is none we may switch. */
static int open_console(int *mode)
{
    int m;
    if (ioctl(STDIN_FILENO, KDGETMODE, &m) == 0) {
        int fd = fcntl(STDIN_FILENO, F_DUPFD_CLOEXEC, 0);
        if (fd >= 0) {
            *mode = m;
            return fd;
        }
    }
    int fd = open("/dev/tty0", O_RDWR | O_CLOEXEC | O_NOCTTY);
    if (fd < 0)
        return -1;
    if (ioctl(fd, KDGETMODE, &m)) {
        close(fd);
        return -1;
    }
    *mode = m;
    return fd;
}

void vl_display_console_enter(void)
{
    if (console_users++)
        return;
    int mode;
    int fd = open_console(&mode);
    if (fd < 0)
        return;
    if (ioctl(fd, KDSETMODE, KD_GRAPHICS)) {
        close(fd); /* not ours to switch (no permission): the console stays as it is */
        return;
    }
    console_mode = mode;
    console_fd = fd;
}

void vl_display_console_restore(void)
{
    int fd = console_fd;
    if (fd >= 0)
        ioctl(fd, KDSETMODE, (int)console_mode);
}

void vl_display_console_leave(void)
{
    if (!console_users || --console_users)
        return;
    int fd = console_fd;
    if (fd < 0)
        return;
    vl_display_console_restore();
    console_fd = -1;
    close(fd);
}
