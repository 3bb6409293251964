/* The fbdev display: the mmapped Linux frame buffer, drawn in place at its stride. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <linux/fb.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>
#include "display_driver.h"
#include "vl_error.h"

typedef struct {
    int fd;
    void *map; /* the whole mapping, for munmap */
    size_t map_len;
    uint8_t *mem; /* the visible page's first pixel */
    size_t line_bytes;
} fbdev_display;

static int fbdev_back_buffer(vl_display *d, uint8_t **pixels, size_t *pitch)
{
    fbdev_display *f = d->drv;
    *pixels = f->mem; /* the mapping is the screen */
    *pitch = f->line_bytes;
    return 0;
}

static int fbdev_present(vl_display *d)
{
    (void)d; /* drawn in place: nothing to hand over */
    return 0;
}

static void fbdev_destroy(vl_display *d)
{
    fbdev_display *f = d->drv;
    vl_display_console_leave();
    munmap(f->map, f->map_len);
    close(f->fd);
    free(f);
}

static const vl_display_ops fbdev_ops = {fbdev_back_buffer, fbdev_present, fbdev_destroy};

/* The kiosk produces R5G6B5 and X8R8G8B8 (red highest); other layouts are refused. */
static int pick_format(const struct fb_var_screeninfo *v, vl_format *out)
{
    if (v->bits_per_pixel == 16 && v->red.offset == 11 && v->green.offset == 5 &&
        v->blue.offset == 0 && v->red.length == 5 && v->green.length == 6) {
        *out = VL_RGB565;
        return 0;
    }
    if (v->bits_per_pixel == 32 && v->red.offset == 16 && v->green.offset == 8 &&
        v->blue.offset == 0 && v->red.length == 8) {
        *out = VL_XRGB8888;
        return 0;
    }
    return -1;
}

int vl_display_fbdev_open(vl_display *d, const char *device, const vl_display_options *o, char *err,
                          size_t err_len)
{
    struct fb_var_screeninfo var;
    struct fb_fix_screeninfo fix;
    int rc;
    (void)o;
    fbdev_display *f = calloc(1, sizeof *f);
    if (!f) {
        snprintf(err, err_len, "%s: out of memory", device);
        return VL_ERR_NOMEM;
    }
    f->fd = open(device, O_RDWR | O_CLOEXEC);
    if (f->fd < 0) {
        snprintf(err, err_len, "%s: cannot open: %s", device, strerror(errno));
        rc = VL_ERR_NO_DEVICE;
        goto fail_alloc;
    }
    if (ioctl(f->fd, FBIOGET_VSCREENINFO, &var) || ioctl(f->fd, FBIOGET_FSCREENINFO, &fix)) {
        snprintf(err, err_len, "%s: not a frame buffer (FBIOGET_*SCREENINFO: %s)", device,
                 strerror(errno));
        rc = VL_ERR_NO_DEVICE;
        goto fail_open;
    }
    if (pick_format(&var, &d->format)) {
        snprintf(err, err_len,
                 "%s: %u bits per pixel (red at %u, green at %u, blue at %u): "
                 "only RGB565 and XRGB8888 are supported",
                 device, var.bits_per_pixel, var.red.offset, var.green.offset, var.blue.offset);
        rc = VL_ERR_UNSUPPORTED;
        goto fail_open;
    }
    size_t bytes_pp = var.bits_per_pixel / 8;
    f->line_bytes = fix.line_length;
    f->map_len = fix.smem_len;
    if (!var.xres || !var.yres || f->line_bytes < (size_t)(var.xoffset + var.xres) * bytes_pp ||
        (size_t)(var.yoffset + var.yres) * f->line_bytes > f->map_len) {
        snprintf(err, err_len, "%s: line length %u and memory %u do not hold %ux%u", device,
                 fix.line_length, fix.smem_len, var.xres, var.yres);
        rc = VL_ERR_UNSUPPORTED;
        goto fail_open;
    }
    f->map = mmap(NULL, f->map_len, PROT_READ | PROT_WRITE, MAP_SHARED, f->fd, 0);
    if (f->map == MAP_FAILED) {
        snprintf(err, err_len, "%s: mmap: %s", device, strerror(errno));
        rc = VL_ERR_IO;
        goto fail_open;
    }
    /* draw into the page being shown (panned displays show one of several) */
    f->mem = (uint8_t *)f->map + (size_t)var.yoffset * f->line_bytes +
             (size_t)var.xoffset * bytes_pp;
    vl_display_console_enter();
    /* what the console or the last program left goes: the screen is ours, black */
    for (uint32_t y = 0; y < var.yres; y++)
        memset(f->mem + (size_t)y * f->line_bytes, 0, (size_t)var.xres * bytes_pp);
    d->ops = &fbdev_ops;
    d->drv = f;
    d->screen_width = var.xres;
    d->screen_height = var.yres;
    d->buffers = 1;
    return 0;

fail_open:
    close(f->fd);
fail_alloc:
    free(f);
    return rc;
}
