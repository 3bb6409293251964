/* voxlum: the desktop tool. Dispatches to one subcommand. */
#include <stdio.h>
#include <string.h>
#include "cli.h"
#include "backend_neon.h"
#if defined(__arm__)
#include <sys/auxv.h>
#endif

#if !defined VL_VERSION || !defined VL_TARGET_ARCH
#error "VL_VERSION and VL_TARGET_ARCH come from cmake/parts/89-install.cmake"
#endif

/* Subcommands that a build may leave out are weak, so the table lists only what is in. */
#pragma weak vl_cmd_accuracy
#pragma weak vl_cmd_capture
#pragma weak vl_cmd_knobs
#pragma weak vl_cmd_kiosk
#pragma weak vl_cmd_reference
#pragma weak vl_cmd_compare
#pragma weak vl_cmd_info
#pragma weak vl_cmd_bench
#pragma weak vl_cmd_render
#pragma weak vl_cmd_convert

static const struct {
    const char *name;
    vl_cmd_fn fn;
    const char *summary;
} commands[] = {
    {"render", vl_cmd_render, "render a scene to PNG, PGM/PPM or PFM"},
    {"reference", vl_cmd_reference, "render a scene in double precision to PFM"},
    {"info", vl_cmd_info, "describe a volume file: dims, type, value range, spacing"},
    {"convert", vl_cmd_convert, "write any volume voxlum reads as NRRD"},
    {"bench", vl_cmd_bench, "time frames of a scene: median, min, max, samples/s"},
    {"compare", vl_cmd_compare, "RMSE, PSNR and maximum error between two images"},
    {"accuracy", vl_cmd_accuracy, "sweep settings: error against the reference vs time"},
    {"capture", vl_cmd_capture, "V4L2 capture devices: list, capture a volume"},
    {"knobs", vl_cmd_knobs, "HID and GPIO knobs: list, monitor"},
    {"kiosk", vl_cmd_kiosk, "the kiosk loop: source, knobs, display (or its simulation)"},
};

static void usage(FILE *f)
{
    fprintf(f, "usage: voxlum COMMAND [ARGS]   (voxlum COMMAND --help for each)\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (commands[i].fn)
            fprintf(f, "  %-10s %s\n", commands[i].name, commands[i].summary);
}

int main(int argc, char **argv)
{
    vl_use_huge_pages();
#if defined(__arm__)
    /* the NEON sample path where the CPU has it (the core reads no OS interface) */
    vl_neon_set_available((getauxval(AT_HWCAP) & HWCAP_ARM_NEON) != 0);
#endif
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("voxlum %s (%s)\n", VL_VERSION, VL_TARGET_ARCH);
        return 0;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (commands[i].fn && !strcmp(argv[1], commands[i].name))
            return commands[i].fn(argc - 1, argv + 1);
    fprintf(stderr, "voxlum: unknown command '%s' (voxlum --help lists them)\n", argv[1]);
    return 2;
}
