/* The file display (desktop): the screen is a buffer in memory the size of the frame, each
 * finished frame written as an 8-bit image, so a kiosk run can be checked against
 * `voxlum render`. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>
#include "display_driver.h"
#include "vl_error.h"
#include "vl_io.h"

typedef struct {
    char pattern[VL_PATH_MAX];
    int numbered;    /* the pattern holds one integer conversion */
    uint64_t frames; /* frames finished */
    uint8_t *fb;     /* the screen: width x height in the display's format */
    uint8_t *out;    /* the same as 8-bit grey or RGB for the file */
} file_display;

static void frame_path(const file_display *f, uint64_t frame, char *buf, size_t len)
{
    if (!f->numbered) {
        snprintf(buf, len, "%s", f->pattern);
        return;
    }
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wformat-nonliteral"
    snprintf(buf, len, f->pattern, (int)frame);
#pragma GCC diagnostic pop
}

static int write_frame(vl_display *d, uint64_t frame)
{
    file_display *f = d->drv;
    char path[VL_PATH_MAX + 32];
    vl_err e = {{0}};
    uint32_t w = d->screen_width, h = d->screen_height;
    vl_pixels_to_u8(f->fb, d->format, (size_t)w * h, f->out);
    frame_path(f, frame, path, sizeof path);
    if (vl_image_save_u8(path, f->out, w, h, d->format == VL_GREY8 ? 1 : 3, &e)) {
        snprintf(d->err, sizeof d->err, "%.255s", e.msg);
        return VL_ERR_IO;
    }
    return 0;
}

static int file_back_buffer(vl_display *d, uint8_t **pixels, size_t *pitch)
{
    file_display *f = d->drv;
    *pixels = f->fb;
    *pitch = (size_t)d->screen_width * vl_format_bytes_per_pixel(d->format);
    return 0;
}

static int file_present(vl_display *d)
{
    file_display *f = d->drv;
    int rc = f->numbered ? write_frame(d, f->frames) : 0;
    f->frames++;
    return rc;
}

static void file_destroy(vl_display *d)
{
    file_display *f = d->drv;
    if (!f->numbered && f->frames && write_frame(d, f->frames - 1))
        fprintf(stderr, "voxlum: display: %s\n", d->err);
    free(f->fb);
    free(f->out);
    free(f);
}

static const vl_display_ops file_ops = {file_back_buffer, file_present, file_destroy};

int vl_display_file_open(vl_display *d, const char *pattern, const vl_display_options *o, char *err,
                         size_t err_len)
{
    int conv = vl_int_pattern_count(pattern);
    if (conv < 0 || conv > 1 || strlen(pattern) >= VL_PATH_MAX) {
        snprintf(err, err_len,
                 "display file:%s: the pattern may hold one %%d (or %%0Nd) "
                 "and nothing else with %%",
                 pattern);
        return VL_ERR_ARG;
    }
    size_t n = strlen(pattern);
    if (!vl_image_png_supported() && n >= 4 && !strcasecmp(pattern + n - 4, ".png")) {
        snprintf(err, err_len,
                 "display file:%s: PNG needs a build with libpng (cmake -DVL_KIOSK_PNG=ON); "
                 "name the files .ppm",
                 pattern);
        return VL_ERR_UNSUPPORTED;
    }
    if (!o->frame_width || !o->frame_height) {
        snprintf(err, err_len,
                 "display file:%s: a file has no screen to follow: give the "
                 "frame's width and height",
                 pattern);
        return VL_ERR_ARG;
    }
    uint32_t w = o->frame_width, h = o->frame_height;
    file_display *f = calloc(1, sizeof *f);
    if (!f) {
        snprintf(err, err_len, "display file:%s: out of memory", pattern);
        return VL_ERR_NOMEM;
    }
    snprintf(f->pattern, sizeof f->pattern, "%s", pattern);
    f->numbered = conv == 1;
    int rc = VL_ERR_NOMEM;
    f->fb = calloc((size_t)w * h, vl_format_bytes_per_pixel(o->scene_format));
    f->out = malloc((size_t)w * h * 3);
    if (!f->fb || !f->out) {
        snprintf(err, err_len, "display file:%s: out of memory for %ux%u", pattern, w, h);
        goto fail;
    }
    /* An unwritable path is an error now, not a message at the end of the run. */
    char path[VL_PATH_MAX + 32];
    frame_path(f, 0, path, sizeof path);
    int existed = access(path, F_OK) == 0;
    FILE *probe = fopen(path, "ab");
    if (!probe) {
        snprintf(err, err_len, "display file:%s: cannot write %s", pattern, path);
        rc = VL_ERR_IO;
        goto fail;
    }
    fclose(probe);
    if (!existed)
        remove(path);
    d->ops = &file_ops;
    d->drv = f;
    d->screen_width = w;
    d->screen_height = h;
    d->format = o->scene_format;
    d->buffers = 1;
    return 0;

fail:
    free(f->fb);
    free(f->out);
    free(f);
    return rc;
}
