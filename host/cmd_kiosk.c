/* voxlum kiosk: the desktop entry to the kiosk program (firmware/kiosk_app.c). */
#include "cli.h"
#include "kiosk_app.h"

int vl_cmd_kiosk(int argc, char **argv)
{
    return vl_kiosk_main(argc, argv, "voxlum kiosk");
}
