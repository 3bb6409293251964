/* The DRM/KMS display through libdrm: a connector and mode, two dumb buffers, and each
 * finished frame shown by a page flip on vblank while the next is drawn into the other. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>
#include <drm_fourcc.h>
#include <xf86drm.h>
#include <xf86drmMode.h>
#include "display_driver.h"
#include "vl_error.h"

/* How long a page flip may take before the screen is called stuck: many frames at the
 * slowest refresh a panel has (24 Hz is 42 ms). */
#define VL_DRM_FLIP_TIMEOUT_MS 1000

typedef struct {
    uint32_t handle, fb_id;
    size_t pitch, size;
    uint8_t *map;
} drm_buffer;

typedef struct {
    int fd;
    char card[64];
    uint32_t connector_id, crtc_id;
    drmModeModeInfo mode;
    drmModeCrtc *saved; /* what the CRTC showed before, put back at close */
    drm_buffer buf[2];
    int back;         /* the buffer drawn into; the other one is shown */
    int flip_pending; /* a flip asked for and not yet done: both are in use */
    int flips;        /* 0 once the driver refused a page flip: set the CRTC */
} drm_display;

static void on_flip(int fd, unsigned int seq, unsigned int sec, unsigned int usec, void *data)
{
    (void)fd, (void)seq, (void)sec, (void)usec;
    ((drm_display *)data)->flip_pending = 0;
}

/* Waits until the flip asked for last is done (the buffer it replaced is free). */
static int wait_flip(vl_display *d)
{
    drm_display *m = d->drv;
    drmEventContext ev = {.version = 2, .page_flip_handler = on_flip};
    while (m->flip_pending) {
        struct pollfd p = {m->fd, POLLIN, 0};
        int n = poll(&p, 1, VL_DRM_FLIP_TIMEOUT_MS);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            snprintf(d->err, sizeof d->err, "%s: no page flip done within %d ms", m->card,
                     VL_DRM_FLIP_TIMEOUT_MS);
            m->flip_pending = 0; /* the next flip tries again rather than waiting on */
            return VL_ERR_IO;
        }
        if (drmHandleEvent(m->fd, &ev)) {
            snprintf(d->err, sizeof d->err, "%s: reading DRM events: %s", m->card, strerror(errno));
            m->flip_pending = 0;
            return VL_ERR_IO;
        }
    }
    return 0;
}

static int drm_back_buffer(vl_display *d, uint8_t **pixels, size_t *pitch)
{
    drm_display *m = d->drv;
    int rc = wait_flip(d);
    *pixels = m->buf[m->back].map;
    *pitch = m->buf[m->back].pitch;
    return rc;
}

static int drm_present(vl_display *d)
{
    drm_display *m = d->drv;
    int rc = wait_flip(d);
    if (rc)
        return rc;
    uint32_t fb = m->buf[m->back].fb_id;
    if (m->flips) {
        if (!drmModePageFlip(m->fd, m->crtc_id, fb, DRM_MODE_PAGE_FLIP_EVENT, m))
            m->flip_pending = 1;
        else if (errno == EINVAL || errno == ENOSYS || errno == EOPNOTSUPP)
            m->flips = 0; /* no flips on this CRTC: mode sets (they wait themselves) */
        else {
            snprintf(d->err, sizeof d->err, "%s: page flip: %s", m->card, strerror(errno));
            return VL_ERR_IO;
        }
    }
    if (!m->flips && drmModeSetCrtc(m->fd, m->crtc_id, fb, 0, 0, &m->connector_id, 1, &m->mode)) {
        snprintf(d->err, sizeof d->err, "%s: set CRTC: %s", m->card, strerror(errno));
        return VL_ERR_IO;
    }
    m->back ^= 1;
    return 0;
}

static void free_buffer(int fd, drm_buffer *b)
{
    if (b->map)
        munmap(b->map, b->size);
    if (b->fb_id)
        drmModeRmFB(fd, b->fb_id);
    if (b->handle)
        drmModeDestroyDumbBuffer(fd, b->handle);
    memset(b, 0, sizeof *b);
}

static void drm_free(drm_display *m)
{
    for (int i = 0; i < 2; i++)
        free_buffer(m->fd, &m->buf[i]);
    if (m->saved)
        drmModeFreeCrtc(m->saved);
    close(m->fd);
    free(m);
}

static void drm_destroy(vl_display *d)
{
    drm_display *m = d->drv;
    wait_flip(d);
    drmModeCrtc *s = m->saved;
    if (s && s->mode_valid)
        drmModeSetCrtc(m->fd, s->crtc_id, s->buffer_id, s->x, s->y, &m->connector_id, 1, &s->mode);
    vl_display_console_leave();
    drm_free(m);
}

static const vl_display_ops drm_ops = {drm_back_buffer, drm_present, drm_destroy};

static void connector_name(const drmModeConnector *c, char *buf, size_t len)
{
    const char *type = drmModeGetConnectorTypeName(c->connector_type);
    snprintf(buf, len, "%s-%u", type ? type : "Unknown", c->connector_type_id);
}

/* The connector named `want` (NULL: the first connected one), connected. NULL with err
 * set naming what there is when none matches. */
static drmModeConnector *find_connector(int fd, const drmModeRes *res, const char *card,
                                        const char *want, char *err, size_t err_len)
{
    char names[160] = "";
    size_t used = 0;
    for (int i = 0; i < res->count_connectors; i++) {
        drmModeConnector *c = drmModeGetConnector(fd, res->connectors[i]);
        if (!c)
            continue;
        char name[48];
        connector_name(c, name, sizeof name);
        int connected = c->connection == DRM_MODE_CONNECTED && c->count_modes > 0;
        if (want ? !strcmp(want, name) : connected) {
            if (connected)
                return c;
            snprintf(err, err_len, "%s: connector %s is not connected", card, name);
            drmModeFreeConnector(c);
            return NULL;
        }
        if (used < sizeof names)
            used += (size_t)snprintf(names + used, sizeof names - used, "%s%s%s", used ? ", " : "",
                                     name, connected ? "" : " (off)");
        drmModeFreeConnector(c);
    }
    if (want)
        snprintf(err, err_len, "%s: no connector %s (there are: %s)", card, want,
                 used ? names : "none");
    else
        snprintf(err, err_len, "%s: no connected connector (there are: %s)", card,
                 used ? names : "none");
    return NULL;
}

/* The mode of that size (the preferred one among several, else the first), or the
 * connector's preferred mode when width is 0. -1 with err listing the sizes if none. */
static int find_mode(const drmModeConnector *c, const char *card, const char *name, uint32_t width,
                     uint32_t height, drmModeModeInfo *out, char *err, size_t err_len)
{
    int best = -1;
    for (int i = 0; i < c->count_modes; i++) {
        const drmModeModeInfo *m = &c->modes[i];
        int fits = !width || (m->hdisplay == width && m->vdisplay == height);
        if (fits && (best < 0 || (m->type & DRM_MODE_TYPE_PREFERRED)))
            best = i;
        if (fits && !width && (m->type & DRM_MODE_TYPE_PREFERRED))
            break;
    }
    if (best >= 0) {
        *out = c->modes[best];
        return 0;
    }
    char sizes[160] = "";
    size_t used = 0;
    for (int i = 0; i < c->count_modes && used < sizeof sizes; i++)
        used += (size_t)snprintf(sizes + used, sizeof sizes - used, "%s%ux%u", i ? ", " : "",
                                 c->modes[i].hdisplay, c->modes[i].vdisplay);
    snprintf(err, err_len, "%s: connector %s has no mode %ux%u (it has: %s)", card, name, width,
             height, sizes);
    return -1;
}

/* A CRTC that can drive the connector: its encoder's, else the first one an encoder of
 * the connector can use. 0 if none. */
static uint32_t find_crtc(int fd, const drmModeRes *res, const drmModeConnector *c)
{
    if (c->encoder_id) {
        drmModeEncoder *e = drmModeGetEncoder(fd, c->encoder_id);
        uint32_t crtc = e ? e->crtc_id : 0;
        drmModeFreeEncoder(e);
        if (crtc)
            return crtc;
    }
    for (int i = 0; i < c->count_encoders; i++) {
        drmModeEncoder *e = drmModeGetEncoder(fd, c->encoders[i]);
        if (!e)
            continue;
        for (int j = 0; j < res->count_crtcs && j < 32; j++) {
            if (e->possible_crtcs & (1u << j)) {
                drmModeFreeEncoder(e);
                return res->crtcs[j];
            }
        }
        drmModeFreeEncoder(e);
    }
    return 0;
}

/* A mapped, black dumb buffer with a frame buffer object in format fourcc. */
static int make_buffer(int fd, uint32_t w, uint32_t h, uint32_t bpp, uint32_t fourcc, drm_buffer *b)
{
    uint32_t pitch;
    uint64_t size, offset;
    if (drmModeCreateDumbBuffer(fd, w, h, bpp, 0, &b->handle, &pitch, &size))
        return -1;
    b->pitch = pitch;
    b->size = (size_t)size;
    uint32_t handles[4] = {b->handle}, pitches[4] = {pitch}, offsets[4] = {0};
    if (drmModeAddFB2(fd, w, h, fourcc, handles, pitches, offsets, &b->fb_id, 0)) {
        b->fb_id = 0;
        return -1;
    }
    if (drmModeMapDumbBuffer(fd, b->handle, &offset))
        return -1;
    void *p = mmap(NULL, b->size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, (off_t)offset);
    if (p == MAP_FAILED)
        return -1;
    b->map = p;
    memset(b->map, 0, b->size);
    return 0;
}

/* Both buffers, in RGB565 when the scene renders that and the driver takes it, else in
 * XRGB8888 (every KMS driver takes that). */
static int make_buffers(vl_display *d, drm_display *m, vl_format scene, char *err, size_t err_len)
{
    uint32_t w = m->mode.hdisplay, h = m->mode.vdisplay;
    for (int attempt = scene == VL_RGB565 ? 0 : 1; attempt < 2; attempt++) {
        int rgb565 = attempt == 0;
        uint32_t bpp = rgb565 ? 16 : 32;
        uint32_t fourcc = rgb565 ? DRM_FORMAT_RGB565 : DRM_FORMAT_XRGB8888;
        if (!make_buffer(m->fd, w, h, bpp, fourcc, &m->buf[0]) &&
            !make_buffer(m->fd, w, h, bpp, fourcc, &m->buf[1])) {
            d->format = rgb565 ? VL_RGB565 : VL_XRGB8888;
            return 0;
        }
        int e = errno;
        free_buffer(m->fd, &m->buf[0]);
        free_buffer(m->fd, &m->buf[1]);
        errno = e;
    }
    snprintf(err, err_len, "%s: cannot make two %ux%u XRGB8888 dumb buffers: %s", m->card, w, h,
             strerror(errno));
    return VL_ERR_NO_DEVICE;
}

/* The connector, mode and CRTC on card m->fd; 0 or VL_ERR_NO_DEVICE with err set. */
static int pick_output(drm_display *m, const vl_display_options *o, char *err, size_t err_len)
{
    drmModeRes *res = drmModeGetResources(m->fd);
    if (!res) {
        snprintf(err, err_len, "%s: not a KMS device (mode resources: %s)", m->card,
                 strerror(errno));
        return VL_ERR_NO_DEVICE;
    }
    const char *want = o->connector && strcmp(o->connector, "auto") ? o->connector : NULL;
    int rc = VL_ERR_NO_DEVICE;
    drmModeConnector *c = find_connector(m->fd, res, m->card, want, err, err_len);
    if (!c)
        goto done_res;
    char name[48];
    connector_name(c, name, sizeof name);
    if (find_mode(c, m->card, name, o->mode_width, o->mode_height, &m->mode, err, err_len))
        goto done_conn;
    m->connector_id = c->connector_id;
    m->crtc_id = find_crtc(m->fd, res, c);
    if (!m->crtc_id) {
        snprintf(err, err_len, "%s: no CRTC can drive connector %s", m->card, name);
        goto done_conn;
    }
    rc = 0;
done_conn:
    drmModeFreeConnector(c);
done_res:
    drmModeFreeResources(res);
    return rc;
}

static int open_card(drm_display *m, const char *path, const vl_display_options *o, char *err,
                     size_t err_len)
{
    snprintf(m->card, sizeof m->card, "%s", path);
    m->fd = open(path, O_RDWR | O_CLOEXEC);
    if (m->fd < 0) {
        snprintf(err, err_len, "%s: cannot open: %s", path, strerror(errno));
        return VL_ERR_NO_DEVICE;
    }
    int rc = pick_output(m, o, err, err_len);
    if (rc) {
        close(m->fd);
        m->fd = -1;
    }
    return rc;
}

/* Without a card named: the first of card0..card15 with a (the) connector connected. */
static int find_card(drm_display *m, const vl_display_options *o, char *err, size_t err_len)
{
    char first_err[256] = "";
    for (int i = 0; i < 16; i++) {
        char path[32], e[256];
        snprintf(path, sizeof path, "/dev/dri/card%d", i);
        if (access(path, F_OK))
            continue;
        if (!open_card(m, path, o, e, sizeof e))
            return 0;
        if (!first_err[0])
            snprintf(first_err, sizeof first_err, "%s", e);
    }
    if (first_err[0])
        snprintf(err, err_len, "display drm: no card to use; %s", first_err);
    else
        snprintf(err, err_len, "display drm: no /dev/dri/card0..15 (no KMS driver loaded?)");
    return VL_ERR_NO_DEVICE;
}

int vl_display_drm_open(vl_display *d, const char *card, const vl_display_options *o, char *err,
                        size_t err_len)
{
    drm_display *m = calloc(1, sizeof *m);
    if (!m) {
        snprintf(err, err_len, "display drm: out of memory");
        return VL_ERR_NOMEM;
    }
    m->fd = -1;
    int rc = card[0] ? open_card(m, card, o, err, err_len) : find_card(m, o, err, err_len);
    if (rc) {
        free(m);
        return rc;
    }
    rc = make_buffers(d, m, o->scene_format, err, err_len);
    if (rc)
        goto fail;
    m->saved = drmModeGetCrtc(m->fd, m->crtc_id);
    vl_display_console_enter();
    if (drmModeSetCrtc(m->fd, m->crtc_id, m->buf[0].fb_id, 0, 0, &m->connector_id, 1, &m->mode)) {
        snprintf(err, err_len, "%s: cannot set mode %ux%u: %s%s", m->card, m->mode.hdisplay,
                 m->mode.vdisplay, strerror(errno),
                 errno == EACCES || errno == EPERM ? " (another program is the DRM master?)" : "");
        vl_display_console_leave();
        rc = VL_ERR_NO_DEVICE;
        goto fail;
    }
    m->back = 1;
    m->flips = 1;
    d->ops = &drm_ops;
    d->drv = m;
    d->screen_width = m->mode.hdisplay;
    d->screen_height = m->mode.vdisplay;
    d->buffers = 2;
    return 0;

fail:
    drm_free(m);
    return rc;
}
