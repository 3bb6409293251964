/* The display: where the kiosk hands over finished tiles, in the display's pixel format. */
#ifndef VL_DISPLAY_H
#define VL_DISPLAY_H

#include <stddef.h>
#include <stdint.h>
#include "render.h"

/*
 * A display takes a frame as tiles: the renderer converts each finished tile to the
 * display's pixel format (vl_display_format) and the loop calls vl_display_flush(area,
 * pixels, stride) for it; once every tile of the frame is flushed, vl_display_frame_done.
 * Drivers copy the tiles out at once (nothing is kept that points into the caller's
 * buffer), so the tile buffer may be reused for the next tile.
 *
 * Drivers:
 *   fbdev:/dev/fbN  the Linux frame buffer (display_fbdev.c): RGB565 or XRGB8888, chosen
 *                   from the device's bits_per_pixel; the frame sits at the top left and
 *                   what lies outside the screen is clipped.
 *   file:PATTERN    desktop (display_file.c): a frame buffer in memory, written as an
 *                   8-bit image (PNG by extension .png, else PGM/PPM) by vl_image_save_u8.
 *                   PATTERN with one integer conversion (out/frame-%04d.png): every frame,
 *                   numbered from 0; without one: only the last frame, written at close.
 *                   The format is the scene's render.format, so the file equals what
 *                   `voxlum render` writes for the same scene.
 *
 * Errors are 0 or a negative VL_ERR_* code; vl_display_error() has the one-line message.
 */

typedef struct vl_display vl_display;

typedef struct {
    int (*flush)(vl_display *d, const vl_area *area, const void *pixels, size_t stride);
    int (*frame_done)(vl_display *d);
    void (*destroy)(vl_display *d);
} vl_display_ops;

struct vl_display {
    const vl_display_ops *ops;
    uint32_t width, height;     /* what the display shows of a frame, pixels */
    vl_format format;           /* the pixel format flush() takes */
    char err[256];              /* the last error, one line */
};

/* "fbdev:/dev/fb0" or "file:PATTERN". frame_w x frame_h is the size of the frames that will
 * be flushed; scene_format is the scene's render.format (the file driver keeps it). On
 * failure err gets one line and the result is VL_ERR_ARG (bad spec), VL_ERR_NO_DEVICE,
 * VL_ERR_UNSUPPORTED (a pixel format the kiosk cannot produce) or VL_ERR_IO. */
int vl_display_open(vl_display **out, const char *spec, uint32_t frame_w, uint32_t frame_h,
                    vl_format scene_format, char *err, size_t err_len);
void vl_display_close(vl_display *d);

static inline vl_format vl_display_format(const vl_display *d) { return d->format; }
static inline const char *vl_display_error(const vl_display *d) { return d->err; }
static inline int vl_display_flush(vl_display *d, const vl_area *a, const void *px, size_t stride)
{
    return d->ops->flush(d, a, px, stride);
}
static inline int vl_display_frame_done(vl_display *d) { return d->ops->frame_done(d); }

/* The drivers behind vl_display_open. */
int vl_display_fbdev_open(vl_display **out, const char *device, char *err, size_t err_len);
int vl_display_file_open(vl_display **out, const char *pattern, uint32_t frame_w,
                         uint32_t frame_h, vl_format format, char *err, size_t err_len);

#endif
