/* voxlum-kiosk: the kiosk program on its own, without the desktop tools. */
#include "kiosk_app.h"

int main(int argc, char **argv)
{
    return vl_kiosk_main(argc, argv, "voxlum-kiosk");
}
