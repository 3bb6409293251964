/* The file display (desktop): a frame buffer in memory, each finished frame written as an
 * 8-bit image, so a kiosk run can be checked against `voxlum render`. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "display.h"
#include "vl_error.h"
#include "vl_io.h"

typedef struct {
    vl_display base;            /* first: the kiosk holds a vl_display * */
    char pattern[VL_PATH_MAX];
    int numbered;               /* the pattern holds one integer conversion */
    uint64_t frames;            /* frames finished */
    size_t bytes_pp;
    uint8_t *fb;                /* width x height in base.format */
    uint8_t *out;               /* the same as 8-bit grey or RGB for the file */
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

static int write_frame(file_display *f, uint64_t frame)
{
    char path[VL_PATH_MAX + 32];
    vl_err e = {{0}};
    uint32_t w = f->base.width, h = f->base.height;
    vl_pixels_to_u8(f->fb, f->base.format, (size_t)w * h, f->out);
    frame_path(f, frame, path, sizeof path);
    if (vl_image_save_u8(path, f->out, w, h, f->base.format == VL_GREY8 ? 1 : 3, &e)) {
        snprintf(f->base.err, sizeof f->base.err, "%.255s", e.msg);
        return VL_ERR_IO;
    }
    return 0;
}

static int file_flush(vl_display *d, const vl_area *a, const void *pixels, size_t stride)
{
    file_display *f = (file_display *)d;
    if (a->x >= d->width || a->y >= d->height)
        return 0;
    uint32_t w = a->width < d->width - a->x ? a->width : d->width - a->x;
    uint32_t h = a->height < d->height - a->y ? a->height : d->height - a->y;
    const uint8_t *src = pixels;
    size_t line = (size_t)d->width * f->bytes_pp;
    for (uint32_t row = 0; row < h; row++)
        memcpy(f->fb + (size_t)(a->y + row) * line + (size_t)a->x * f->bytes_pp,
               src + (size_t)row * stride, (size_t)w * f->bytes_pp);
    return 0;
}

static int file_frame_done(vl_display *d)
{
    file_display *f = (file_display *)d;
    int rc = f->numbered ? write_frame(f, f->frames) : 0;
    f->frames++;
    return rc;
}

static void file_destroy(vl_display *d)
{
    file_display *f = (file_display *)d;
    if (!f->numbered && f->frames && write_frame(f, f->frames - 1))
        fprintf(stderr, "voxlum: display: %s\n", f->base.err);
    free(f->fb);
    free(f->out);
    free(f);
}

static const vl_display_ops file_ops = {file_flush, file_frame_done, file_destroy};

int vl_display_file_open(vl_display **out, const char *pattern, uint32_t frame_w,
                         uint32_t frame_h, vl_format format, char *err, size_t err_len)
{
    *out = NULL;
    int conv = vl_int_pattern_count(pattern);
    if (conv < 0 || conv > 1 || strlen(pattern) >= VL_PATH_MAX) {
        snprintf(err, err_len, "display file:%s: the pattern may hold one %%d (or %%0Nd) "
                 "and nothing else with %%", pattern);
        return VL_ERR_ARG;
    }
    file_display *f = calloc(1, sizeof *f);
    if (!f) {
        snprintf(err, err_len, "display file:%s: out of memory", pattern);
        return VL_ERR_NOMEM;
    }
    snprintf(f->pattern, sizeof f->pattern, "%s", pattern);
    f->numbered = conv == 1;
    f->bytes_pp = vl_format_bytes_per_pixel(format);
    f->fb = calloc((size_t)frame_w * frame_h, f->bytes_pp);
    f->out = malloc((size_t)frame_w * frame_h * 3);
    if (!f->fb || !f->out) {
        snprintf(err, err_len, "display file:%s: out of memory for %ux%u", pattern, frame_w,
                 frame_h);
        file_destroy(&f->base);
        return VL_ERR_NOMEM;
    }
    f->base.ops = &file_ops;
    f->base.width = frame_w;
    f->base.height = frame_h;
    f->base.format = format;
    /* An unwritable path is an error now, not a message at the end of the run. */
    char path[VL_PATH_MAX + 32];
    frame_path(f, 0, path, sizeof path);
    int existed = access(path, F_OK) == 0;
    FILE *probe = fopen(path, "ab");
    if (!probe) {
        snprintf(err, err_len, "display file:%s: cannot write %s", pattern, path);
        free(f->fb);
        free(f->out);
        free(f);
        return VL_ERR_IO;
    }
    fclose(probe);
    if (!existed)
        remove(path);
    *out = &f->base;
    return 0;
}
