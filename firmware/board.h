/* The board file (boards/<board>/board.conf): display, render, kiosk and source settings
 * of one board, and its knob mapping. Keys: docs/kiosk.md. */
#ifndef VL_BOARD_H
#define VL_BOARD_H

#include <stddef.h>
#include <stdint.h>
#include "display.h"
#include "knob.h"
#include "scene.h"
#include "vl_io.h"

/* As VL_V4L2_MAX_CTRLS (v4l2_source.h), which the kiosk passes them to. */
#define VL_BOARD_MAX_CTRLS 8

/* The display's own fit modes (display.h). */
typedef vl_display_fit vl_board_fit;

/* Every key is optional: has_* says whether the file gave it (command-line options and
 * --set override what it gives; what neither gives keeps the program's default). */
typedef struct {
    char name[64], cpu[64];
    uint32_t memory_mb; /* 0: not given */

    char display_device[VL_PATH_MAX];     /* drm, drm:/dev/dri/cardN, fbdev:..., sdl, file:... */
    char connector[32];                   /* "auto" (default) or a libdrm connector name */
    uint32_t mode_width, mode_height;     /* 0 x 0: auto (the preferred mode) */
    vl_board_fit fit;                     /* default integer */
    uint32_t render_width, render_height; /* 0: follow the display */

    int has_tile, has_threads, has_format;
    uint32_t tile, threads;
    vl_format format;

    int has_frame_budget, has_idle, has_overlay, has_overlay_seconds;
    double frame_budget_ms, idle_ms, overlay_seconds;
    int overlay;

    char source_device[VL_PATH_MAX];    /* v4l2:/dev/videoN or file:PATH[@RATE]; "" not given */
    uint32_t pixel_fourcc;              /* 0: auto */
    char input[32];                     /* "" not given */
    int marker;                         /* 1: slice index from the marker row */
    char ctrls[VL_BOARD_MAX_CTRLS][64]; /* "NAME=VALUE" V4L2 controls, set on every open */
    uint32_t n_ctrls;
} vl_board;

void vl_board_defaults(vl_board *b);
/* Parses a whole board file's text; name is its path (for messages). The [knobs] section
 * goes to knobs (which the caller has filled with defaults or earlier sources). On error
 * err gets "NAME:LINE: problem" naming the key or section, and the result is
 * VL_ERR_FORMAT. */
int vl_board_parse(vl_board *b, vl_knob_config *knobs, const char *text, size_t len,
                   const char *name, char *err, size_t err_len);
/* One key as from --set section.key=value, through the same key table; 0 or negative with
 * err naming the key. vl_board_has_section: whether the table has keys in section. */
int vl_board_set(vl_board *b, const char *section, const char *key, const char *value, vl_err *err);
int vl_board_has_section(const char *section);
/* A V4L2 pixel format as the board file and the --source options name it (auto, GREY,
 * Y10, Y12, Y16); 0 for auto. 0, or VL_ERR_FORMAT. */
int vl_board_fourcc_parse(const char *name, uint32_t *fourcc);
/* A source spec with options, "v4l2:/dev/videoN,input=1,format=GREY,marker=on,
 * ctrl=brightness=100": the device path goes to device (cap bytes); each option is the
 * [source] key of that name (format is pixel_format) and is set in b. A spec without
 * options only fills device. 0, or negative with err naming the option. */
int vl_board_source_options(vl_board *b, const char *spec, char *device, size_t cap, vl_err *err);

#endif
