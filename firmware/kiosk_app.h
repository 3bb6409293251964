/* The kiosk program: options, board file, scene, source, display, and the event loop.
 * `voxlum-kiosk` (firmware/app/kiosk_main.c) and `voxlum kiosk` (host/cmd_kiosk.c) both
 * run it. */
#ifndef VL_KIOSK_APP_H
#define VL_KIOSK_APP_H

/* prog names the program in messages ("voxlum-kiosk", "voxlum kiosk"). Returns the exit
 * status: 0, 1 (could not start), 2 (bad arguments). */
int vl_kiosk_main(int argc, char **argv, const char *prog);

#endif
