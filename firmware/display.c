/* Display specs to drivers, and what every driver shares: the frame's placement on the
 * screen (centred, scaled by the fit rule, never clipped), the frame's own copy, and the
 * changed area each frame so that a double-buffered screen is brought up to date. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "display_driver.h"
#include "overlay.h"
#include "vl_error.h"
#include "vl_io.h"

static const char *fit_name(vl_display_fit f)
{
    return f == VL_FIT_INTEGER ? "integer" : f == VL_FIT_LETTERBOX ? "letterbox" : "centre";
}

/* The frame's footprint on the screen, or VL_ERR_ARG when the rule cannot make it fit. */
static int compute_place(vl_display *d, vl_display_fit fit, char *err, size_t err_len)
{
    uint64_t fw = d->frame_width, fh = d->frame_height;
    uint64_t sw = d->screen_width, sh = d->screen_height;
    uint64_t w = fw, h = fh;
    if (fit == VL_FIT_LETTERBOX) {
        /* the side that limits the scale spans the screen; the other keeps the aspect */
        if (sw * fh <= sh * fw) {
            w = sw;
            h = fh * sw / fw;
        } else {
            h = sh;
            w = fw * sh / fh;
        }
        if (!w || !h) {
            snprintf(err, err_len,
                     "display: a %llux%llu frame letterboxed on a %llux%llu "
                     "screen leaves no pixel",
                     (unsigned long long)fw, (unsigned long long)fh, (unsigned long long)sw,
                     (unsigned long long)sh);
            return VL_ERR_ARG;
        }
    } else if (fw <= sw && fh <= sh && fit == VL_FIT_INTEGER) {
        uint64_t k = sw / fw < sh / fh ? sw / fw : sh / fh;
        w = fw * k;
        h = fh * k;
    }
    if (w > sw || h > sh) {
        snprintf(err, err_len,
                 "display: the %llux%llu frame is larger than the %llux%llu "
                 "screen (fit %s does not scale down; fit = letterbox does)",
                 (unsigned long long)fw, (unsigned long long)fh, (unsigned long long)sw,
                 (unsigned long long)sh, fit_name(fit));
        return VL_ERR_ARG;
    }
    d->place = (vl_area){(uint32_t)((sw - w) / 2), (uint32_t)((sh - h) / 2), (uint32_t)w,
                         (uint32_t)h};
    return 0;
}

/* The frame's size when the options leave it (or one side of it) to the screen. */
static void follow_screen(vl_display *d, const vl_display_options *o)
{
    uint64_t sw = d->screen_width, sh = d->screen_height;
    d->frame_width = o->frame_width;
    d->frame_height = o->frame_height;
    if (!o->frame_width && !o->frame_height) {
        d->frame_width = (uint32_t)sw;
        d->frame_height = (uint32_t)sh;
    } else if (!o->frame_width) {
        d->frame_width = (uint32_t)((o->frame_height * sw + sh / 2) / sh);
    } else if (!o->frame_height) {
        d->frame_height = (uint32_t)((o->frame_width * sh + sw / 2) / sw);
    }
    if (!d->frame_width)
        d->frame_width = 1;
    if (!d->frame_height)
        d->frame_height = 1;
}

int vl_display_open_driver(vl_display **out, vl_display_driver_open open, const char *arg,
                           const vl_display_options *opts, char *err, size_t err_len)
{
    vl_display_options defaults;
    if (!opts) {
        vl_display_options_default(&defaults);
        opts = &defaults;
    }
    *out = NULL;
    vl_display *d = calloc(1, sizeof *d);
    if (!d) {
        snprintf(err, err_len, "display: out of memory");
        return VL_ERR_NOMEM;
    }
    int rc = open(d, arg, opts, err, err_len);
    if (rc)
        goto fail_alloc;
    follow_screen(d, opts);
    rc = compute_place(d, opts->fit, err, err_len);
    if (rc)
        goto fail_driver;
    d->bytes_pp = vl_format_bytes_per_pixel(d->format);
    d->frame = calloc((size_t)d->frame_width * d->frame_height, d->bytes_pp);
    d->col_src = malloc(sizeof *d->col_src * d->place.width);
    d->row_src = malloc(sizeof *d->row_src * d->place.height);
    if (!d->frame || !d->col_src || !d->row_src) {
        snprintf(err, err_len, "display: out of memory for a %ux%u frame", d->frame_width,
                 d->frame_height);
        rc = VL_ERR_NOMEM;
        goto fail_buffers;
    }
    /* screen pixel i of the footprint shows frame pixel floor(i * frame / footprint) */
    for (uint32_t i = 0; i < d->place.width; i++)
        d->col_src[i] = (uint32_t)((uint64_t)i * d->frame_width / d->place.width);
    for (uint32_t i = 0; i < d->place.height; i++)
        d->row_src[i] = (uint32_t)((uint64_t)i * d->frame_height / d->place.height);
    *out = d;
    return 0;

fail_buffers:
    free(d->frame);
    free(d->col_src);
    free(d->row_src);
fail_driver:
    d->ops->destroy(d);
fail_alloc:
    free(d);
    return rc;
}

int vl_display_open_with(vl_display **out, const char *spec, const vl_display_options *opts,
                         char *err, size_t err_len)
{
    *out = NULL;
    if (!strcmp(spec, "drm"))
        return vl_display_open_driver(out, vl_display_drm_open, "", opts, err, err_len);
    if (!strncmp(spec, "drm:", 4) && spec[4])
        return vl_display_open_driver(out, vl_display_drm_open, spec + 4, opts, err, err_len);
    if (!strncmp(spec, "fbdev:", 6) && spec[6])
        return vl_display_open_driver(out, vl_display_fbdev_open, spec + 6, opts, err, err_len);
    if (!strcmp(spec, "sdl"))
        return vl_display_open_driver(out, vl_display_sdl_open, "", opts, err, err_len);
    if (!strncmp(spec, "file:", 5) && spec[5])
        return vl_display_open_driver(out, vl_display_file_open, spec + 5, opts, err, err_len);
    snprintf(err, err_len,
             "display '%s': expected drm, drm:/dev/dri/cardN, fbdev:/dev/fbN, "
             "sdl or file:PATTERN",
             spec);
    return VL_ERR_ARG;
}

int vl_display_open(vl_display **out, const char *spec, uint32_t frame_w, uint32_t frame_h,
                    vl_format scene_format, char *err, size_t err_len)
{
    vl_display_options o;
    vl_display_options_default(&o);
    o.frame_width = frame_w;
    o.frame_height = frame_h;
    o.scene_format = scene_format;
    return vl_display_open_with(out, spec, &o, err, err_len);
}

void vl_display_close(vl_display *d)
{
    if (!d)
        return;
    d->ops->destroy(d);
    free(d->frame);
    free(d->col_src);
    free(d->row_src);
    free(d);
}

vl_format vl_display_format(const vl_display *d)
{
    return d->format;
}
uint32_t vl_display_width(const vl_display *d)
{
    return d->frame_width;
}
uint32_t vl_display_height(const vl_display *d)
{
    return d->frame_height;
}
uint32_t vl_display_screen_width(const vl_display *d)
{
    return d->screen_width;
}
uint32_t vl_display_screen_height(const vl_display *d)
{
    return d->screen_height;
}
vl_area vl_display_placement(const vl_display *d)
{
    return d->place;
}
const char *vl_display_error(const vl_display *d)
{
    return d->err;
}

/* The smallest area holding a and b; an area of width 0 is empty. */
static vl_area area_union(vl_area a, vl_area b)
{
    if (!a.width || !a.height)
        return b;
    if (!b.width || !b.height)
        return a;
    uint32_t x0 = a.x < b.x ? a.x : b.x, y0 = a.y < b.y ? a.y : b.y;
    uint32_t x1 = a.x + a.width > b.x + b.width ? a.x + a.width : b.x + b.width;
    uint32_t y1 = a.y + a.height > b.y + b.height ? a.y + a.height : b.y + b.height;
    return (vl_area){x0, y0, x1 - x0, y1 - y0};
}

int vl_display_flush(vl_display *d, const vl_area *a, const void *pixels, size_t stride)
{
    if (a->x > d->frame_width || a->width > d->frame_width - a->x || a->y > d->frame_height ||
        a->height > d->frame_height - a->y) {
        snprintf(d->err, sizeof d->err,
                 "display: tile %ux%u at (%u, %u) lies outside the "
                 "%ux%u frame",
                 a->width, a->height, a->x, a->y, d->frame_width, d->frame_height);
        return VL_ERR_ARG;
    }
    size_t line = (size_t)d->frame_width * d->bytes_pp;
    const uint8_t *src = pixels;
    for (uint32_t row = 0; row < a->height; row++)
        memcpy(d->frame + (size_t)(a->y + row) * line + (size_t)a->x * d->bytes_pp,
               src + (size_t)row * stride, (size_t)a->width * d->bytes_pp);
    d->damage[0] = area_union(d->damage[0], *a);
    return 0;
}

/* The first footprint pixel (along one axis) showing frame pixel `at` or one after it:
 * the i with floor(i * frame / foot) >= at, i.e. ceil(at * foot / frame). */
static uint32_t first_shown(uint32_t at, uint32_t frame, uint32_t foot)
{
    return (uint32_t)(((uint64_t)at * foot + frame - 1) / frame);
}

/* One screen line of the footprint, columns [c0, c1), from frame line `src`. */
static void scale_line(const vl_display *d, const uint8_t *src, uint8_t *dst, uint32_t c0,
                       uint32_t c1)
{
    const uint32_t *cs = d->col_src;
    switch (d->bytes_pp) {
    case 1:
        for (uint32_t c = c0; c < c1; c++)
            dst[c] = src[cs[c]];
        break;
    case 2:
        for (uint32_t c = c0; c < c1; c++)
            memcpy(dst + 2 * (size_t)c, src + 2 * (size_t)cs[c], 2);
        break;
    case 3:
        for (uint32_t c = c0; c < c1; c++)
            memcpy(dst + 3 * (size_t)c, src + 3 * (size_t)cs[c], 3);
        break;
    default:
        for (uint32_t c = c0; c < c1; c++)
            memcpy(dst + 4 * (size_t)c, src + 4 * (size_t)cs[c], 4);
        break;
    }
}

/* Draws frame area a, scaled, into the screen buffer; each screen line is built once and
 * copied to the lines that repeat it. */
static void place_area(const vl_display *d, vl_area a, uint8_t *screen, size_t pitch)
{
    const vl_area *p = &d->place;
    uint32_t c0 = first_shown(a.x, d->frame_width, p->width);
    uint32_t c1 = first_shown(a.x + a.width, d->frame_width, p->width);
    uint32_t r0 = first_shown(a.y, d->frame_height, p->height);
    uint32_t r1 = first_shown(a.y + a.height, d->frame_height, p->height);
    uint8_t *origin = screen + (size_t)p->y * pitch + (size_t)p->x * d->bytes_pp;
    size_t frame_line = (size_t)d->frame_width * d->bytes_pp;
    for (uint32_t r = r0; r < r1; r++) {
        uint8_t *dst = origin + (size_t)r * pitch;
        if (r > r0 && d->row_src[r] == d->row_src[r - 1])
            memcpy(dst + (size_t)c0 * d->bytes_pp, dst - pitch + (size_t)c0 * d->bytes_pp,
                   (size_t)(c1 - c0) * d->bytes_pp);
        else
            scale_line(d, d->frame + (size_t)d->row_src[r] * frame_line, dst, c0, c1);
    }
}

void vl_display_set_overlay(vl_display *d, const char *const *lines, int n_lines)
{
    if (n_lines < 0)
        n_lines = 0;
    if (n_lines > VL_DISPLAY_OVERLAY_LINES)
        n_lines = VL_DISPLAY_OVERLAY_LINES;
    for (int i = 0; i < n_lines; i++)
        snprintf(d->overlay[i], sizeof d->overlay[i], "%s", lines[i] ? lines[i] : "");
    d->overlay_lines = n_lines;
}

/* The frame pixels that footprint box b shows (b relative to the footprint's corner). */
static vl_area frame_area_of(const vl_display *d, vl_area b)
{
    if (!b.width || !b.height)
        return b;
    uint32_t x0 = d->col_src[b.x], x1 = d->col_src[b.x + b.width - 1] + 1;
    uint32_t y0 = d->row_src[b.y], y1 = d->row_src[b.y + b.height - 1] + 1;
    return (vl_area){x0, y0, x1 - x0, y1 - y0};
}

int vl_display_frame_done(vl_display *d)
{
    /* a second buffer last drawn two frames ago misses the frame before this one too */
    vl_area stale = d->buffers > 1 ? area_union(d->damage[0], d->damage[1]) : d->damage[0];
    int back = d->buffers > 1 ? (int)(d->presents % 2) : 0;
    /* where this buffer holds an overlay, the frame goes back first */
    stale = area_union(stale, frame_area_of(d, d->overlay_box[back]));
    if ((stale.width && stale.height) || d->overlay_lines) {
        uint8_t *screen;
        size_t pitch;
        int rc = d->ops->back_buffer(d, &screen, &pitch);
        if (rc)
            return rc;
        place_area(d, stale, screen, pitch);
        const char *lines[VL_DISPLAY_OVERLAY_LINES];
        for (int i = 0; i < d->overlay_lines; i++)
            lines[i] = d->overlay[i];
        uint8_t *origin = screen + (size_t)d->place.y * pitch + (size_t)d->place.x * d->bytes_pp;
        d->overlay_box[back] = vl_overlay_draw(origin, d->place.width, d->place.height, pitch,
                                               d->format, lines, d->overlay_lines);
    }
    d->damage[1] = d->damage[0];
    d->damage[0] = (vl_area){0, 0, 0, 0};
    int rc = d->ops->present(d);
    if (!rc)
        d->presents++; /* a buffer not shown stays the back buffer */
    return rc;
}

int vl_display_snapshot(vl_display *d, const char *path)
{
    size_t n = (size_t)d->frame_width * d->frame_height;
    int channels = d->format == VL_GREY8 ? 1 : 3;
    uint8_t *u8 = malloc(n * (size_t)channels);
    if (!u8) {
        snprintf(d->err, sizeof d->err, "snapshot %s: out of memory", path);
        return VL_ERR_NOMEM;
    }
    vl_pixels_to_u8(d->frame, d->format, n, u8);
    vl_err e = {{0}};
    int rc = vl_image_save_u8(path, u8, d->frame_width, d->frame_height, channels, &e);
    free(u8);
    if (rc) {
        snprintf(d->err, sizeof d->err, "snapshot: %.240s", e.msg);
        return VL_ERR_IO;
    }
    return 0;
}

/* Drivers this build was made without say so when asked for. */
#ifndef VL_HAVE_DRM
int vl_display_drm_open(vl_display *d, const char *arg, const vl_display_options *o, char *err,
                        size_t err_len)
{
    (void)d, (void)arg, (void)o;
    snprintf(err, err_len, "display drm: this build has no DRM (libdrm-dev was not found)");
    return VL_ERR_UNSUPPORTED;
}
#endif
#ifndef VL_HAVE_SDL2
int vl_display_sdl_open(vl_display *d, const char *arg, const vl_display_options *o, char *err,
                        size_t err_len)
{
    (void)d, (void)arg, (void)o;
    snprintf(err, err_len, "display sdl: this build has no SDL2 (libsdl2-dev was not found)");
    return VL_ERR_UNSUPPORTED;
}
#endif
