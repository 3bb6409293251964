/* The display: where the kiosk hands over finished tiles, in the display's pixel format. */
#ifndef VL_DISPLAY_H
#define VL_DISPLAY_H

#include <stddef.h>
#include <stdint.h>
#include "render.h"

/*
 * A display takes a frame as tiles: the renderer converts each finished tile to the
 * display's pixel format (vl_display_format) and the loop calls vl_display_flush(area,
 * pixels, stride) for it; once every changed tile of the frame is flushed,
 * vl_display_frame_done shows the frame. Tiles are copied out at once (nothing is kept that
 * points into the caller's buffer), so the tile buffer may be reused for the next tile.
 * Tiles not flushed keep what the previous frames put there, on every driver (the double
 * buffered ones bring their back buffer up to date themselves).
 *
 * Placement (display.c, the same for every driver): the frame is centred on the screen,
 * scaled by the `fit` rule, and the rest of the screen is black. A frame that does not fit
 * and is not scaled down is an error at open that names both sizes, never a clipped picture.
 *   VL_FIT_INTEGER    the largest integer scale that fits (1 or more), centred
 *   VL_FIT_LETTERBOX  the largest scale that keeps the aspect ratio (up or down), centred;
 *                     each screen pixel shows the frame pixel under its top left corner
 *   VL_FIT_CENTRE     1:1, centred
 *
 * Drivers (the spec given to vl_display_open):
 *   drm, drm:/dev/dri/cardN  DRM/KMS through libdrm (display_drm.c): two dumb buffers, the
 *                   finished frame shown by a page flip on vblank. Without a card, the
 *                   first card with a connected connector; the connector by name
 *                   (HDMI-A-1, DSI-1, Virtual-1) or the first connected one; the mode by
 *                   size or the connector's preferred one. XRGB8888, or RGB565 when the
 *                   scene renders rgb565.
 *   fbdev:/dev/fbN  the Linux frame buffer (display_fbdev.c): RGB565 or XRGB8888, chosen
 *                   from the device's bits_per_pixel; drawn in place (one buffer).
 *   sdl             a desktop window through SDL2 (display_sdl.c; only in builds that
 *                   found SDL2): the window is the frame's size (640x480 when the frame
 *                   follows the screen). Closing the window sends the process SIGTERM.
 *   file:PATTERN    desktop (display_file.c): each frame written as an 8-bit image (PNG
 *                   by extension .png, else PGM/PPM) by vl_image_save_u8. PATTERN with one
 *                   integer conversion (out/frame-%04d.png): every frame, numbered from
 *                   0; without one: only the last frame, written at close. The screen is
 *                   the frame and the format is the scene's render.format, so the file
 *                   equals what `voxlum render` writes for the same scene.
 * drm and fbdev switch the console (stdin when it is a virtual terminal, else /dev/tty0)
 * to KD_GRAPHICS while open, so the kernel's text console does not draw over the picture,
 * and back to text at close; vl_display_console_restore does that from a signal handler.
 *
 * Errors are 0 or a negative VL_ERR_* code; vl_display_error() has the one-line message.
 */

typedef struct vl_display vl_display;

typedef enum { VL_FIT_INTEGER, VL_FIT_LETTERBOX, VL_FIT_CENTRE } vl_display_fit;

typedef struct {
    /* The frame (render) size in pixels. 0 x 0: the screen's size; one of them 0: that one
     * from the other and the screen's aspect ratio. The file driver needs both. */
    uint32_t frame_width, frame_height;
    vl_format scene_format; /* the scene's render.format (file keeps it, drm prefers it) */
    const char *connector;  /* DRM connector name; NULL or "auto": the first connected */
    uint32_t mode_width, mode_height; /* DRM mode; 0 x 0: the connector's preferred mode */
    vl_display_fit fit;
} vl_display_options;

/* The defaults: frame follows the screen, rgb565, connector and mode auto, fit integer. */
void vl_display_options_default(vl_display_options *o);
/* Board-file values: "integer" | "letterbox" | "centre" (also "center"); "auto" or
 * "WIDTHxHEIGHT". 0, or VL_ERR_ARG with a one-line message naming the value in err. */
int vl_display_parse_fit(const char *s, vl_display_fit *out, char *err, size_t err_len);
int vl_display_parse_mode(const char *s, uint32_t *width, uint32_t *height, char *err,
                          size_t err_len);

/* Opens the display of `spec` (see above) with the options (NULL: the defaults). On
 * failure err gets one line and the result is VL_ERR_ARG (bad spec, a frame that does not
 * fit), VL_ERR_NO_DEVICE, VL_ERR_UNSUPPORTED (a pixel format the kiosk cannot produce, a
 * driver this build lacks), VL_ERR_NOMEM or VL_ERR_IO. */
int vl_display_open_with(vl_display **out, const char *spec, const vl_display_options *opts,
                         char *err, size_t err_len);
/* The same with the default options and the frame frame_w x frame_h in scene_format. */
int vl_display_open(vl_display **out, const char *spec, uint32_t frame_w, uint32_t frame_h,
                    vl_format scene_format, char *err, size_t err_len);
/* Shows nothing more, gives the screen and the console back, frees d (NULL: nothing). */
void vl_display_close(vl_display *d);

vl_format vl_display_format(const vl_display *d); /* the pixel format flush takes */
uint32_t vl_display_width(const vl_display *d);   /* the frame's size, pixels */
uint32_t vl_display_height(const vl_display *d);
uint32_t vl_display_screen_width(const vl_display *d); /* the screen's (mode's) size */
uint32_t vl_display_screen_height(const vl_display *d);
/* Where the frame lands on the screen, in screen pixels. */
vl_area vl_display_placement(const vl_display *d);
const char *vl_display_error(const vl_display *d);

/* A tile of the frame (area in frame pixels, within the frame). 0 or VL_ERR_ARG. */
int vl_display_flush(vl_display *d, const vl_area *area, const void *pixels, size_t stride);
/* Shows the frame: its changed part placed on the screen, then flipped or written. */
int vl_display_frame_done(vl_display *d);
/* The overlay (overlay.h) drawn on the screen over the frame from the next frame_done
 * on, at the top left of the frame's footprint, at the screen's scale; up to
 * VL_DISPLAY_OVERLAY_LINES lines of VL_DISPLAY_OVERLAY_CHARS characters are kept (copied;
 * longer ones are cut). n_lines 0 takes it away. The frame itself (what flush gave, what
 * a snapshot writes) never holds the overlay, so with none the screen is the frame. */
#define VL_DISPLAY_OVERLAY_LINES 8
#define VL_DISPLAY_OVERLAY_CHARS 80
void vl_display_set_overlay(vl_display *d, const char *const *lines, int n_lines);

/* Writes the last frame flushed, at the frame's size, as an 8-bit image (PNG when path
 * ends in .png and the build has libpng, else PGM/PPM). 0 or VL_ERR_IO (message in d). */
int vl_display_snapshot(vl_display *d, const char *path);

/* Puts the console back into text mode if a display switched it to graphics: idempotent,
 * async-signal-safe (one ioctl), for a fatal signal's handler or atexit. */
void vl_display_console_restore(void);

#endif
