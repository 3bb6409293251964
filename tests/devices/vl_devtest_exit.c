/* vl_devtest_exit: ends the device-test VM with a status the host sees (qemu isa-debug-exit). */
#define _DEFAULT_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <sys/io.h>

/* qemu runs with -device isa-debug-exit,iobase=0xf4,iosize=4: writing v to port 0xf4
 * ends qemu with status 2v+1, so 0 failures reads 1 on the host and N failures 2N+1. */
#define VL_DEBUG_EXIT_PORT 0xf4

int main(int argc, char **argv)
{
    long failures = argc > 1 ? strtol(argv[1], NULL, 10) : 0;
    if (failures < 0)
        failures = 0;
    if (failures > 100)
        failures = 100;
    if (ioperm(VL_DEBUG_EXIT_PORT, 4, 1)) {
        perror("vl_devtest_exit: ioperm");
        return 1;
    }
    outb((unsigned char)failures, VL_DEBUG_EXIT_PORT);
    fprintf(stderr, "vl_devtest_exit: still running: no isa-debug-exit device?\n");
    return 1;
}
