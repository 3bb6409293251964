/* What a display driver gives display.c: a screen of known size and format, a buffer to
 * draw the next frame into, and a way to show it. Placement, the frame's copy and the
 * tracking of what changed are display.c's, the same for every driver. */
#ifndef VL_DISPLAY_DRIVER_H
#define VL_DISPLAY_DRIVER_H

#include "display.h"

typedef struct {
    /* The buffer the next frame is drawn into: its first pixel and its line pitch. */
    int (*back_buffer)(vl_display *d, uint8_t **pixels, size_t *pitch_bytes);
    /* Shows the back buffer (flip, window update, file write); the other buffer, if any,
     * becomes the back buffer. */
    int (*present)(vl_display *d);
    /* Frees the driver's state (d->drv) and gives the device back; d itself stays. */
    void (*destroy)(vl_display *d);
} vl_display_ops;

struct vl_display {
    /* set by the driver's open */
    const vl_display_ops *ops;
    void *drv;
    uint32_t screen_width, screen_height;
    vl_format format;
    int buffers; /* 1: drawn in place; 2: double buffered (flipped) */
    /* set by display.c */
    uint32_t frame_width, frame_height;
    size_t bytes_pp;
    uint8_t *frame;              /* the frame as flushed, frame_width x bytes_pp a line */
    vl_area place;               /* the frame's scaled footprint on the screen */
    uint32_t *col_src, *row_src; /* per screen column/row of place: the frame's */
    vl_area damage[2];           /* frame pixels changed this frame and the one before */
    /* the overlay: its lines (copied), and the box drawn into each buffer (footprint
     * pixels), put back from the frame before the next overlay is drawn there */
    char overlay[VL_DISPLAY_OVERLAY_LINES][VL_DISPLAY_OVERLAY_CHARS + 1];
    int overlay_lines;
    vl_area overlay_box[2];
    uint64_t presents; /* frames shown: presents % buffers is the back buffer */
    char err[256];     /* the last error, one line */
};

/* A driver's open: fills ops, drv, screen size, format and buffers of d (which is zeroed),
 * with every buffer cleared to black (all bytes 0, in every format). `arg` is the spec
 * after the driver's name and colon ("" when none). 0, or a VL_ERR_* with err set. */
typedef int (*vl_display_driver_open)(vl_display *d, const char *arg, const vl_display_options *o,
                                      char *err, size_t err_len);

/* vl_display_open_with for a given driver (the tests give one of their own). */
int vl_display_open_driver(vl_display **out, vl_display_driver_open open, const char *arg,
                           const vl_display_options *opts, char *err, size_t err_len);

int vl_display_drm_open(vl_display *d, const char *arg, const vl_display_options *o, char *err,
                        size_t err_len);
int vl_display_fbdev_open(vl_display *d, const char *arg, const vl_display_options *o, char *err,
                          size_t err_len);
int vl_display_sdl_open(vl_display *d, const char *arg, const vl_display_options *o, char *err,
                        size_t err_len);
int vl_display_file_open(vl_display *d, const char *arg, const vl_display_options *o, char *err,
                         size_t err_len);

/* The console in graphics mode while a screen driver runs (display_console.c): enter
 * is best effort (no console, no permission: nothing changes), leave undoes it. */
void vl_display_console_enter(void);
void vl_display_console_leave(void);

#endif
