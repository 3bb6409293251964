/* The kiosk: commit slices, feed knob events to the mapping, choose coarse, partial or
 * full frames under the budget, flush only the tiles that changed, keep going through
 * device errors. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "camera.h"
#include "footprint.h"
#include "kiosk.h"
#include "knobs_dev.h"
#include "vl_error.h"
#include "vl_pool.h"

#define MAX_EVENTS 64
#define MAX_WAKE_FDS 16
#define NONE UINT64_MAX

/* Coarse levels, finest first: the step multiplied, the resolution divided. The step goes
 * up first because the extinction table makes any step exact for a homogeneous stretch
 * (only thin features and sharp transfer-function peaks lose), while a lower resolution
 * blurs every edge; the order is a judgement, the times below are measured. `cost` is the share of the full frame's time
 * assumed until a level has been measured. */
typedef struct {
    double step_factor;
    uint32_t divisor;
    double cost;
} coarse_level;
static const coarse_level levels[] = {
    {2, 1, 0.5},  {4, 1, 0.25},  {8, 1, 0.14},   {4, 2, 0.07},
    {8, 2, 0.04}, {8, 4, 0.012}, {16, 4, 0.008},
};
#define N_LEVELS (int)(sizeof levels / sizeof levels[0])

typedef enum { LOG_HID, LOG_GPIO, LOG_PREPARE, LOG_DISPLAY, LOG_COMMIT, LOG_SITES } log_site;
typedef struct {
    uint64_t last_us, repeats;
    int active;
} log_state;

typedef enum { SHOWN_NONE, SHOWN_COARSE, SHOWN_REFINED } shown_kind;

struct vl_kiosk {
    vl_kiosk_config cfg;
    vl_kiosk_parts parts;
    vl_scene base;  /* the scene as given */
    vl_scene scene; /* under the mapping: what the full-quality frame renders */
    vl_renderer *renderer;
    vl_pool *pool;
    uint32_t threads;
    vl_knob_map map;
    vl_knob_config knob_cfg;
    vl_knobs_hid *hid;
    vl_knobs_gpio *gpio;
    uint64_t gpio_next_try_us;
    struct {
        char path[64];
        int fd;
    } wake[MAX_WAKE_FDS];
    int n_wake;

    uint32_t width, height, bpp;
    vl_format format;
    size_t stride;       /* of frame and small */
    uint8_t *frame;      /* what the renderer made, whole frame */
    uint8_t *small;      /* a coarse frame before scaling up */
    uint8_t *scratch;    /* one tile per worker */
    size_t scratch_tile; /* bytes per worker's tile */
    uint32_t tile, grid_w, grid_h;
    uint8_t *dirty;        /* grid tiles to flush */
    uint8_t *touched;      /* renderer tiles to render (partial frames) */
    uint8_t *tile_changed; /* renderer tiles whose pixels changed (written by workers) */

    uint64_t *slice_gen; /* generation of each slice as last shown */
    uint32_t dirty_z0, dirty_z1;
    int slices_pending;
    unsigned changes; /* VL_KNOB_CHANGED_* not yet rendered */
    /* VL_CHANGED_* since the renderer's last prepare, and which scene that prepare was
     * given: 0 none (or a failed one), 1 the full scene, 2 + L coarse level L */
    unsigned prep_changed;
    int prep_scene;
    uint64_t cause_us; /* the first input since the last frame, NONE if none */
    uint64_t slice_arrival_us;
    uint64_t last_input_us; /* the last knob event that changed a parameter */
    uint64_t last_slice_us; /* the last commit */
    uint64_t prev_slice_us; /* the one before: slices "pour in" when it is recent */
    int coarse_for_slices; /* the coarse frame up was for slices whose partial frame missed the budget */
    shown_kind showing;
    int overlay_dirty;

    double full_ms;  /* measured, <0 until then */
    double flush_ms; /* measured: compose, flush and frame_done */
    double level_ms[N_LEVELS];
    int calibrated;
    int level; /* the last coarse level used */

    vl_kiosk_status st;
    uint64_t rate_start_us, rate_frames, rate_slices;
    uint64_t origin_us; /* the first update's time: the overlay's "since" clock */
    int started;
    vl_kiosk_counters c;
    log_state logs[LOG_SITES];
};

/* ---- logging ---- */

static void log_stderr(void *user, const char *line)
{
    (void)user;
    fprintf(stderr, "voxlum kiosk: %s\n", line);
}

void vl_kiosk_config_defaults(vl_kiosk_config *c)
{
    memset(c, 0, sizeof *c);
    c->frame_budget_ms = 100;
    c->idle_ms = 250;
    c->overlay = 1;
    c->overlay_seconds = 2;
    c->coarse = 1;
    c->log_repeat_s = 60;
    c->gpio_retry_ms = 2000;
    c->log = log_stderr;
}

static void say(vl_kiosk *k, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void say(vl_kiosk *k, const char *fmt, ...)
{
    char line[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    k->cfg.log(k->cfg.log_user, line);
}

static void log_limited(vl_kiosk *k, log_site site, uint64_t now_us, const char *msg)
{
    log_state *s = &k->logs[site];
    if (s->active && now_us - s->last_us < (uint64_t)k->cfg.log_repeat_s * 1000000) {
        s->repeats++;
        return;
    }
    if (s->active && s->repeats)
        say(k, "%s (%llu more times)", msg, (unsigned long long)s->repeats);
    else
        say(k, "%s", msg);
    s->active = 1;
    s->repeats = 0;
    s->last_us = now_us;
}

static void log_cleared(vl_kiosk *k, log_site site, const char *what)
{
    log_state *s = &k->logs[site];
    if (!s->active)
        return;
    say(k, "%s (after %llu more failures)", what, (unsigned long long)s->repeats);
    s->active = 0;
}

/* ---- knob devices ---- */

static void open_gpio(vl_kiosk *k, uint64_t now_us)
{
    char err[256] = "", msg[400];
    if (vl_knobs_gpio_create(&k->gpio, k->knob_cfg.encoders, k->knob_cfg.n_encoders, err,
                             sizeof err) == 0) {
        log_cleared(k, LOG_GPIO, "knobs: GPIO encoders ready");
        return;
    }
    k->gpio = NULL;
    k->gpio_next_try_us = now_us + (uint64_t)k->cfg.gpio_retry_ms * 1000;
    snprintf(msg, sizeof msg, "knobs: %s; rendering on, trying again every %u ms", err,
             k->cfg.gpio_retry_ms);
    log_limited(k, LOG_GPIO, now_us, msg);
}

static void open_knobs(vl_kiosk *k)
{
    uint64_t now = vl_knobs_now_us();
    if (k->knob_cfg.n_hid) {
        if (vl_knobs_hid_create(&k->hid, k->knob_cfg.hid, k->knob_cfg.n_hid,
                                k->knob_cfg.hid_rescan_ms))
            log_limited(k, LOG_HID, now, "knobs: hidapi cannot start; no HID dials");
        else if (vl_knobs_hid_open_count(k->hid) == 0) {
            char msg[160];
            snprintf(msg, sizeof msg, "knobs: no HID dial matches yet; looking again every %u ms",
                     k->knob_cfg.hid_rescan_ms ? k->knob_cfg.hid_rescan_ms : 1000);
            log_limited(k, LOG_HID, now, msg);
        }
    }
    if (k->knob_cfg.n_encoders)
        open_gpio(k, now);
}

static void close_knobs(vl_kiosk *k)
{
    for (int i = 0; i < k->n_wake; i++)
        close(k->wake[i].fd);
    k->n_wake = 0;
    vl_knobs_gpio_destroy(k->gpio);
    vl_knobs_hid_destroy(k->hid);
    k->gpio = NULL;
    k->hid = NULL;
}

/* Our own reader of every open hidraw node, so the loop can poll for reports. */
static void sync_wake_fds(vl_kiosk *k)
{
    int n_open = k->hid ? vl_knobs_hid_open_count(k->hid) : 0;
    for (int i = 0; i < k->n_wake; i++) {
        int still = 0;
        for (int j = 0; j < n_open && !still; j++)
            still = !strcmp(k->wake[i].path, vl_knobs_hid_open_path(k->hid, j));
        if (!still) {
            close(k->wake[i].fd);
            k->wake[i--] = k->wake[--k->n_wake];
        }
    }
    for (int j = 0; j < n_open && k->n_wake < MAX_WAKE_FDS; j++) {
        const char *p = vl_knobs_hid_open_path(k->hid, j);
        int have = 0;
        for (int i = 0; i < k->n_wake && !have; i++)
            have = !strcmp(k->wake[i].path, p);
        if (have || strlen(p) >= sizeof k->wake[0].path)
            continue;
        int fd = open(p, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
        if (fd < 0)
            continue; /* the dial is still read; only its wake-up is missing */
        snprintf(k->wake[k->n_wake].path, sizeof k->wake[0].path, "%s", p);
        k->wake[k->n_wake++].fd = fd;
    }
}

static void drain_wake_fds(vl_kiosk *k)
{
    char buf[256];
    for (int i = 0; i < k->n_wake; i++)
        while (read(k->wake[i].fd, buf, sizeof buf) > 0)
            ;
}

int vl_kiosk_knob_fds(vl_kiosk *k, int *fds, int max)
{
    int n = 0;
    for (int i = 0; i < k->n_wake && n < max; i++)
        fds[n++] = k->wake[i].fd;
    if (k->gpio)
        n += vl_knobs_gpio_fds(k->gpio, fds + n, max - n);
    return n;
}

/* The parameter the event moved, for the overlay: the first that differs. */
static void note_param(vl_kiosk *k, const vl_knob_params *before, uint64_t t_us)
{
    const vl_knob_params *p = &k->map.p;
    const struct {
        double a, b;
        vl_knob_param id;
    } pairs[] = {
        {before->opacity_scale, p->opacity_scale, VL_PARAM_OPACITY_SCALE},
        {before->window_centre, p->window_centre, VL_PARAM_WINDOW_CENTRE},
        {before->window_width, p->window_width, VL_PARAM_WINDOW_WIDTH},
        {before->threshold, p->threshold, VL_PARAM_THRESHOLD},
        {before->preset, p->preset, VL_PARAM_PRESET},
        {before->azimuth_deg, p->azimuth_deg, VL_PARAM_AZIMUTH_DEG},
        {before->elevation_deg, p->elevation_deg, VL_PARAM_ELEVATION_DEG},
    };
    for (size_t i = 0; i < sizeof pairs / sizeof pairs[0]; i++)
        if (pairs[i].a != pairs[i].b) {
            k->st.param = vl_knob_param_name(pairs[i].id);
            k->st.value = pairs[i].b;
            k->st.param_us = t_us;
            k->overlay_dirty = 1;
            return;
        }
}

static void feed_one(vl_kiosk *k, const vl_knob_event *e)
{
    vl_knob_params before = k->map.p;
    unsigned bits = vl_knob_map_feed(&k->map, e);
    k->c.knob_events++;
    if (!bits)
        return;
    note_param(k, &before, e->time_us);
    k->changes |= bits;
    if (k->cause_us == NONE || e->time_us < k->cause_us)
        k->cause_us = e->time_us;
    if (k->last_input_us == NONE || e->time_us > k->last_input_us)
        k->last_input_us = e->time_us;
}

void vl_kiosk_inject(vl_kiosk *k, const vl_knob_event *ev, int n)
{
    for (int i = 0; i < n; i++)
        feed_one(k, &ev[i]);
}

static void poll_devices(vl_kiosk *k, uint64_t now_us)
{
    vl_knob_event ev[MAX_EVENTS];
    uint64_t dev_now = vl_knobs_now_us();
    int n = 0;
    if (k->hid) {
        char note[256];
        drain_wake_fds(k);
        n += vl_knobs_hid_poll(k->hid, dev_now, ev, MAX_EVENTS);
        while (vl_knobs_hid_notice(k->hid, note, sizeof note)) {
            say(k, "knobs: hid %s", note);
            k->logs[LOG_HID].active = 0;
        }
        sync_wake_fds(k);
    }
    if (!k->gpio && k->knob_cfg.n_encoders && dev_now >= k->gpio_next_try_us)
        open_gpio(k, dev_now);
    if (k->gpio)
        n += vl_knobs_gpio_poll(k->gpio, dev_now, ev + n, MAX_EVENTS - n, NULL);
    for (int i = 0; i < n; i++) {
        /* device events are on CLOCK_MONOTONIC; a virtual clock takes them as of now */
        if (k->cfg.virtual_clock)
            ev[i].time_us = now_us;
        feed_one(k, &ev[i]);
    }
}

/* ---- create / destroy ---- */

static int make_buffers(vl_kiosk *k, char *err, size_t err_len)
{
    const vl_scene_render *rs = &k->base.render;
    k->width = rs->width;
    k->height = rs->height;
    k->format = vl_display_format(k->parts.display);
    k->bpp = (uint32_t)vl_format_bytes_per_pixel(k->format);
    k->stride = (size_t)k->width * k->bpp;
    k->tile = rs->tile ? rs->tile : 32;
    k->grid_w = (k->width + k->tile - 1) / k->tile;
    k->grid_h = (k->height + k->tile - 1) / k->tile;
    size_t bytes = k->stride * k->height;
    k->scratch_tile = (size_t)k->tile * k->tile * 4;
    k->frame = calloc(1, bytes);
    k->small = calloc(1, bytes);
    k->scratch = malloc(k->scratch_tile * vl_pool_threads(k->pool));
    k->dirty = calloc((size_t)k->grid_w * k->grid_h, 1);
    /* the renderer's grid has at most as many tiles as pixels */
    k->touched = calloc((size_t)k->width * k->height, 1);
    k->tile_changed = calloc((size_t)k->width * k->height, 1);
    k->slice_gen = calloc(vl_volume_dims(k->parts.volume)[2], sizeof *k->slice_gen);
    if (!k->frame || !k->small || !k->scratch || !k->dirty || !k->touched || !k->tile_changed ||
        !k->slice_gen)
        goto fail;
    return VL_OK;
fail:
    snprintf(err, err_len, "kiosk: out of memory for %ux%u pixels", k->width, k->height);
    return VL_ERR_NOMEM;
}

static void set_scene(vl_kiosk *k, const vl_scene *s, const vl_knob_config *knobs)
{
    k->base = *s;
    k->scene = *s;
    if (knobs)
        k->knob_cfg = *knobs;
    else
        vl_knob_config_defaults(&k->knob_cfg);
    vl_knob_map_init(&k->map, &k->knob_cfg, &k->scene);
    vl_knob_map_take_changes(&k->map);
    k->prep_scene = 0; /* a new scene: the next prepare redoes everything */
}

/* Prepares scene s, which is the full scene (which = 1) or coarse level L's (2 + L),
 * telling the renderer what changed since its last prepare: what the knobs and slices
 * changed if that prepare was of the same kind of scene, else everything (a coarse
 * level's step, size and pixel differ from the full scene's). */
static int prepare_scene(vl_kiosk *k, const vl_scene *s, int which)
{
    unsigned changed = which == k->prep_scene ? k->prep_changed : VL_CHANGED_ALL;
    int rc = vl_renderer_prepare_changed(k->renderer, s, changed);
    k->prep_changed = 0;
    k->prep_scene = rc ? 0 : which;
    return rc;
}

int vl_kiosk_create(vl_kiosk **out, const vl_kiosk_config *cfg, const vl_kiosk_parts *parts,
                    char *err, size_t err_len)
{
    *out = NULL;
    if (!parts->scene || !parts->volume || !parts->display) {
        snprintf(err, err_len, "kiosk: a scene, a volume and a display are needed");
        return VL_ERR_ARG;
    }
    vl_kiosk *k = calloc(1, sizeof *k);
    if (!k) {
        snprintf(err, err_len, "kiosk: out of memory");
        return VL_ERR_NOMEM;
    }
    k->cfg = *cfg;
    if (!k->cfg.log)
        k->cfg.log = log_stderr;
    k->parts = *parts;
    set_scene(k, parts->scene, parts->knobs);
    k->cause_us = k->last_input_us = k->last_slice_us = k->prev_slice_us = k->slice_arrival_us =
        NONE;
    k->full_ms = -1;
    for (int i = 0; i < N_LEVELS; i++)
        k->level_ms[i] = -1;
    k->st.overlay_seconds = k->cfg.overlay_seconds;
    k->st.source = parts->inbox ? VL_SOURCE_LIVE : VL_SOURCE_NONE;
    k->threads = k->cfg.threads ? k->cfg.threads : k->base.render.threads;
    int rc = vl_pool_create(&k->pool, k->threads);
    if (rc) {
        snprintf(err, err_len, "kiosk: cannot start the render threads");
        goto fail;
    }
    const vl_scene_render *rs = &k->base.render;
    rc = vl_renderer_create(&k->renderer, parts->volume, rs->width, rs->height);
    if (rc) {
        snprintf(err, err_len, "kiosk: cannot make a %ux%u renderer: %s", rs->width, rs->height,
                 vl_strerror(rc));
        goto fail;
    }
    rc = make_buffers(k, err, err_len);
    if (rc)
        goto fail;
    open_knobs(k);
    sync_wake_fds(k);
    *out = k;
    return VL_OK;
fail:
    vl_kiosk_destroy(k);
    return rc;
}

void vl_kiosk_destroy(vl_kiosk *k)
{
    if (!k)
        return;
    close_knobs(k);
    free(k->frame);
    free(k->small);
    free(k->scratch);
    free(k->dirty);
    free(k->touched);
    free(k->tile_changed);
    free(k->slice_gen);
    vl_renderer_destroy(k->renderer);
    vl_pool_destroy(k->pool);
    free(k);
}

int vl_kiosk_reload(vl_kiosk *k, const vl_scene *scene, const vl_knob_config *knobs, char *err,
                    size_t err_len)
{
    if (scene->render.width != k->width || scene->render.height != k->height ||
        scene->render.format != k->base.render.format ||
        (scene->render.tile ? scene->render.tile : 32) != k->tile) {
        snprintf(err, err_len,
                 "reload: the image size, format and tile must stay %ux%u %s "
                 "tile %u (restart the kiosk to change them)",
                 k->width, k->height, vl_format_name(k->base.render.format), k->tile);
        return VL_ERR_ARG;
    }
    close_knobs(k);
    set_scene(k, scene, knobs);
    open_knobs(k);
    sync_wake_fds(k);
    k->changes |= VL_KNOB_CHANGED_TF | VL_KNOB_CHANGED_CAMERA;
    k->full_ms = -1;
    k->calibrated = 0;
    for (int i = 0; i < N_LEVELS; i++)
        k->level_ms[i] = -1;
    return VL_OK;
}

/* ---- rendering ---- */

typedef struct {
    vl_kiosk *k;
    uint8_t *dst;        /* frame or small */
    const uint8_t *only; /* renderer tiles to render, NULL: all */
    int compare;         /* 1: copy a tile into dst only where it changed */
    int abortable;       /* 1: stop when cfg.input_pending says input waits */
    uint64_t t0_us;
    atomic_int aborted;
} frame_job;

static void mark_area(vl_kiosk *k, vl_area a)
{
    if (!a.width || !a.height)
        return;
    uint32_t x1 = (a.x + a.width - 1) / k->tile, y1 = (a.y + a.height - 1) / k->tile;
    if (x1 >= k->grid_w)
        x1 = k->grid_w - 1;
    if (y1 >= k->grid_h)
        y1 = k->grid_h - 1;
    for (uint32_t y = a.y / k->tile; y <= y1; y++)
        for (uint32_t x = a.x / k->tile; x <= x1; x++)
            k->dirty[(size_t)y * k->grid_w + x] = 1;
}

static void render_tile_job(void *ctx, uint32_t t, uint32_t worker)
{
    frame_job *job = ctx;
    vl_kiosk *k = job->k;
    k->tile_changed[t] = 0;
    if ((job->only && !job->only[t]) || atomic_load(&job->aborted))
        return;
    /* the loop's own thread asks, between its tiles, whether input waits */
    if (job->abortable && worker == 0 &&
        k->cfg.input_pending(k->cfg.input_user, vl_fw_now_us() - job->t0_us)) {
        atomic_store(&job->aborted, 1);
        return;
    }
    vl_renderer_render_tile(k->renderer, t);
    vl_area a = vl_renderer_tile_area(k->renderer, t);
    uint8_t *dst = job->dst + (size_t)a.y * k->stride + (size_t)a.x * k->bpp;
    size_t row = (size_t)a.width * k->bpp;
    if (!job->compare || row * a.height > k->scratch_tile) {
        vl_renderer_tile_pixels(k->renderer, t, k->format, dst, k->stride);
        k->tile_changed[t] = 1;
        return;
    }
    uint8_t *tmp = k->scratch + k->scratch_tile * worker;
    vl_renderer_tile_pixels(k->renderer, t, k->format, tmp, row);
    int differs = 0;
    for (uint32_t y = 0; y < a.height && !differs; y++)
        differs = memcmp(dst + y * k->stride, tmp + y * row, row) != 0;
    if (!differs)
        return;
    for (uint32_t y = 0; y < a.height; y++)
        memcpy(dst + y * k->stride, tmp + y * row, row);
    k->tile_changed[t] = 1;
}

/* Renders the prepared frame's tiles (all, or those in only) into dst. With abortable
 * (and compare), stops early when input waits; returns 1 then. The tiles already
 * copied are marked dirty either way, so a later frame flushes them. */
static int run_tiles_abortable(vl_kiosk *k, uint8_t *dst, const uint8_t *only, int compare,
                               int abortable, uint64_t t0_us)
{
    frame_job job = {k, dst, only, compare, abortable && compare && k->cfg.input_pending, t0_us, 0};
    atomic_init(&job.aborted, 0);
    uint32_t n = vl_renderer_tile_count(k->renderer);
    vl_pool_run(k->pool, n, render_tile_job, &job, 0);
    if (!compare)
        return 0;
    /* the grid tiles of every renderer tile that changed (marked after the run: the
     * dirty map is not shared with the workers) */
    for (uint32_t t = 0; t < n; t++)
        if (k->tile_changed[t])
            mark_area(k, vl_renderer_tile_area(k->renderer, t));
    return atomic_load(&job.aborted);
}

static void run_tiles(vl_kiosk *k, uint8_t *dst, const uint8_t *only, int compare)
{
    run_tiles_abortable(k, dst, only, compare, 0, 0);
}

/* A coarse frame at level L: the scene with a larger step and/or a lower resolution,
 * scaled up by repeating pixels. */
static int render_coarse(vl_kiosk *k, int L)
{
    const coarse_level *lv = &levels[L];
    vl_scene s = k->scene;
    uint32_t f = lv->divisor;
    s.render.step_vox *= lv->step_factor;
    s.render.width = (k->width + f - 1) / f;
    s.render.height = (k->height + f - 1) / f;
    if (!s.camera.pixel_size_fit)
        s.camera.pixel_size_vox *= f;
    int rc = prepare_scene(k, &s, 2 + L);
    if (rc)
        return rc;
    if (f == 1) {
        run_tiles(k, k->frame, NULL, 0);
    } else {
        size_t small_stride = (size_t)s.render.width * k->bpp;
        size_t saved = k->stride;
        k->stride = small_stride;
        run_tiles(k, k->small, NULL, 0);
        k->stride = saved;
        for (uint32_t y = 0; y < k->height; y++) {
            const uint8_t *src = k->small + (size_t)(y / f) * small_stride;
            uint8_t *dst = k->frame + (size_t)y * k->stride;
            for (uint32_t x = 0; x < k->width; x++)
                memcpy(dst + (size_t)x * k->bpp, src + (size_t)(x / f) * k->bpp, k->bpp);
        }
    }
    memset(k->dirty, 1, (size_t)k->grid_w * k->grid_h);
    return VL_OK;
}

/* Marks the renderer tiles whose rays can cross slices dirty_z0..dirty_z1 (of the frame
 * just prepared with the full scene). Returns how many. */
static uint32_t touched_tiles(vl_kiosk *k)
{
    uint32_t n = vl_renderer_tile_count(k->renderer);
    const uint32_t *dims = vl_volume_dims(k->parts.volume);
    const double *sp = vl_volume_spacing(k->parts.volume);
    vl_camera cam;
    double lo[3], hi[3];
    vl_area fp = {0, 0, k->width, k->height};
    int r = -1;
    if (vl_camera_setup(&cam, &k->scene.camera, dims, sp, k->width, k->height) == 0) {
        vl_slices_sample_box(dims, sp, k->dirty_z0, k->dirty_z1, lo, hi);
        r = vl_camera_box_footprint(&cam, lo, hi, &fp);
    }
    uint32_t count = 0;
    for (uint32_t t = 0; t < n; t++) {
        vl_area a = vl_renderer_tile_area(k->renderer, t);
        int hit = r < 0 || (r == 1 && a.x < fp.x + fp.width && fp.x < a.x + a.width &&
                            a.y < fp.y + fp.height && fp.y < a.y + a.height);
        k->touched[t] = (uint8_t)hit;
        count += (uint32_t)hit;
    }
    return count;
}

/* ---- what the overlay says ---- */

static double q_to_data(vl_value_map m, uint16_t q)
{
    return m.offset + m.scale * q;
}

/* The data's range (from the bricks) against the values the transfer function shows. */
static void check_black(vl_kiosk *k)
{
    vl_bricks b = vl_volume_bricks(k->parts.volume);
    size_t n = (size_t)b.n[0] * b.n[1] * b.n[2];
    uint16_t lo = 65535, hi = 0;
    for (size_t i = 0; i < n; i++) {
        lo = b.min_q16[i] < lo ? b.min_q16[i] : lo;
        hi = b.max_q16[i] > hi ? b.max_q16[i] : hi;
    }
    vl_value_map m = vl_volume_map(k->parts.volume);
    const vl_scene_transfer *tf = &k->scene.transfer;
    double vmin = HUGE_VAL, vmax = -HUGE_VAL;
    for (int i = 0; i < tf->n_points; i++) {
        const vl_tf_point *p = &tf->points[i];
        int shows = p->opacity > 0 && (p->r > 0 || p->g > 0 || p->b > 0);
        /* linear between points: a visible point makes the stretch to each neighbour
         * visible up to that neighbour; the ends hold beyond the first and last */
        if (!shows)
            continue;
        double a = i > 0 ? tf->points[i - 1].value : -HUGE_VAL;
        double z = i + 1 < tf->n_points ? tf->points[i + 1].value : HUGE_VAL;
        vmin = a < vmin ? a : vmin;
        vmax = z > vmax ? z : vmax;
    }
    k->st.data_min = q_to_data(m, lo);
    k->st.data_max = q_to_data(m, hi);
    k->st.visible_min = vmin;
    k->st.visible_max = vmax;
    int black = n && hi >= lo && (vmin > vmax || k->st.data_max <= vmin || k->st.data_min >= vmax);
    if (black != k->st.black)
        k->overlay_dirty = 1;
    k->st.black = black;
}

static const char *source_words(vl_source_state s)
{
    switch (s) {
    case VL_SOURCE_LIVE:
        return "live";
    case VL_SOURCE_WAITING:
        return "waiting for the device";
    case VL_SOURCE_STALLED:
        return "stalled";
    case VL_SOURCE_LOST:
        return "device lost, retrying";
    case VL_SOURCE_DONE:
        return "file ended";
    default:
        return "none";
    }
}

/* One line, cut to the overlay's width (a long number must not spill into the next). */
static void put_line(char *line, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void put_line(char *line, const char *fmt, ...)
{
    char buf[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    size_t n = strlen(buf);
    if (n >= VL_OVERLAY_LINE_MAX)
        n = VL_OVERLAY_LINE_MAX - 1;
    memcpy(line, buf, n);
    line[n] = 0;
}

int vl_kiosk_overlay_lines(const vl_kiosk_status *st, uint64_t now_us,
                           char lines[VL_OVERLAY_MAX_LINES][VL_OVERLAY_LINE_MAX])
{
    int n = 0;
    if (st->param && now_us >= st->param_us &&
        (double)(now_us - st->param_us) < st->overlay_seconds * 1e6)
        put_line(lines[n++], "%s %.4g", st->param, st->value);
    if (st->source == VL_SOURCE_STALLED)
        put_line(lines[n++], "source: stalled since %.1f s", (double)st->source_since_us / 1e6);
    else if (st->source != VL_SOURCE_NONE)
        put_line(lines[n++], "source: %s", source_words(st->source));
    put_line(lines[n++], "%.1f frames/s %.1f slices/s", st->frame_hz, st->slice_hz);
    if (st->black)
        put_line(lines[n++], "black: data %.4g..%.4g, visible %.4g..%.4g", st->data_min,
                 st->data_max, st->visible_min, st->visible_max);
    return n;
}

/* Hands the overlay's lines to the display, which draws them on the screen over the frame
 * at the next frame_done; the frame itself stays as rendered (a snapshot, or the file
 * display's frame, equals `voxlum render`). Returns the frame to flush. */
static const uint8_t *compose(vl_kiosk *k, uint64_t now_us)
{
    if (!k->cfg.overlay)
        return k->frame;
    char text[VL_OVERLAY_MAX_LINES][VL_OVERLAY_LINE_MAX];
    const char *lines[VL_OVERLAY_MAX_LINES];
    int n = vl_kiosk_overlay_lines(&k->st, now_us - k->origin_us, text);
    for (int i = 0; i < n; i++)
        lines[i] = text[i];
    vl_display_set_overlay(k->parts.display, lines, n);
    return k->frame;
}

/* Flushes the dirty grid tiles, then ends the frame. Returns the tiles flushed. */
static uint32_t flush_dirty(vl_kiosk *k, uint64_t now_us, int *display_rc)
{
    const uint8_t *src = compose(k, now_us);
    vl_display *d = k->parts.display;
    uint32_t count = 0;
    int rc = 0;
    for (uint32_t ty = 0; ty < k->grid_h; ty++)
        for (uint32_t tx = 0; tx < k->grid_w; tx++) {
            uint8_t *flag = &k->dirty[(size_t)ty * k->grid_w + tx];
            if (!*flag)
                continue;
            *flag = 0;
            vl_area a = {tx * k->tile, ty * k->tile, k->tile, k->tile};
            if (a.x + a.width > k->width)
                a.width = k->width - a.x;
            if (a.y + a.height > k->height)
                a.height = k->height - a.y;
            int frc = vl_display_flush(d, &a, src + (size_t)a.y * k->stride + (size_t)a.x * k->bpp,
                                       k->stride);
            if (frc && !rc)
                rc = frc;
            count++;
        }
    int drc = vl_display_frame_done(d);
    *display_rc = rc ? rc : drc;
    return count;
}

/* ---- one update ---- */

static void commit_slices(vl_kiosk *k, uint64_t now_us)
{
    if (!k->parts.inbox)
        return;
    int committed = vl_slice_inbox_commit(k->parts.inbox, k->parts.volume);
    if (committed < 0) {
        log_limited(k, LOG_COMMIT, now_us, "source: a slice did not fit the volume (dropped)");
        return;
    }
    if (committed == 0)
        return;
    uint32_t depth = vl_volume_dims(k->parts.volume)[2];
    for (uint32_t z = 0; z < depth; z++) {
        uint64_t g = vl_volume_slice_generation(k->parts.volume, z);
        if (g == k->slice_gen[z])
            continue;
        k->slice_gen[z] = g;
        k->prep_changed |= VL_CHANGED_SLICES;
        if (!k->slices_pending || z < k->dirty_z0)
            k->dirty_z0 = z;
        if (!k->slices_pending || z > k->dirty_z1)
            k->dirty_z1 = z;
        k->slices_pending = 1;
    }
    k->c.slices_shown += (uint64_t)committed;
    k->rate_slices += (uint64_t)committed;
    uint64_t arrival = k->slice_arrival_us != NONE ? k->slice_arrival_us : now_us;
    k->slice_arrival_us = NONE;
    if (k->cause_us == NONE || arrival < k->cause_us)
        k->cause_us = arrival;
    k->prev_slice_us = k->last_slice_us;
    k->last_slice_us = now_us;
}

void vl_kiosk_note_slices(vl_kiosk *k, uint64_t arrival_us)
{
    if (k->slice_arrival_us == NONE || arrival_us < k->slice_arrival_us)
        k->slice_arrival_us = arrival_us;
}

void vl_kiosk_set_source_state(vl_kiosk *k, vl_source_state s, uint64_t since_us)
{
    if (k->st.source != s || k->st.source_since_us != since_us)
        k->overlay_dirty = 1;
    k->st.source = s;
    k->st.source_since_us = since_us;
}

static void apply_changes(vl_kiosk *k)
{
    /* only what changed is taken over: an untouched camera stays exactly the scene's */
    if (k->changes & VL_KNOB_CHANGED_TF) {
        vl_knob_map_transfer(&k->map, &k->scene.transfer);
        k->prep_changed |= VL_CHANGED_TRANSFER;
    }
    if (k->changes & VL_KNOB_CHANGED_CAMERA) {
        k->prep_changed |= VL_CHANGED_CAMERA;
        k->scene.camera.azimuth_deg = k->map.p.azimuth_deg;
        k->scene.camera.elevation_deg = k->map.p.elevation_deg;
    }
}

static double estimate_ms(const vl_kiosk *k, int L)
{
    if (k->level_ms[L] >= 0)
        return k->level_ms[L];
    return k->full_ms >= 0 ? k->full_ms * levels[L].cost : 0;
}

/* The finest level whose measured time, with the flush's, fits half the budget (the
 * coarsest when none does): a knob event that comes just after a coarse frame started
 * waits for it, so its own frame is flushed within two coarse frames of it. */
static int choose_level(const vl_kiosk *k)
{
    double flush = k->flush_ms > 0 ? k->flush_ms : 0;
    for (int L = 0; L < N_LEVELS; L++)
        if (estimate_ms(k, L) + flush <= 0.5 * k->cfg.frame_budget_ms)
            return L;
    return N_LEVELS - 1;
}

/* The trade measured: each coarse level rendered once (into the scratch frame, nothing
 * shown) on the data and view of the first full frame. */
static void calibrate(vl_kiosk *k)
{
    k->calibrated = 1;
    for (int L = 0; L < N_LEVELS; L++) {
        const coarse_level *lv = &levels[L];
        vl_scene s = k->scene;
        uint32_t f = lv->divisor;
        s.render.step_vox *= lv->step_factor;
        s.render.width = (k->width + f - 1) / f;
        s.render.height = (k->height + f - 1) / f;
        if (!s.camera.pixel_size_fit)
            s.camera.pixel_size_vox *= f;
        uint64_t t0 = vl_fw_now_us();
        if (prepare_scene(k, &s, 2 + L))
            return;
        size_t saved = k->stride;
        k->stride = (size_t)s.render.width * k->bpp;
        run_tiles(k, k->small, NULL, 0);
        k->stride = saved;
        k->level_ms[L] = (double)(vl_fw_now_us() - t0) / 1e3;
    }
}

static void measured(double *slot, double ms)
{
    /* a running mean that follows a change in a few frames but not one slow frame */
    *slot = *slot < 0 ? ms : 0.7 * *slot + 0.3 * ms;
}

typedef enum { DO_NOTHING, DO_OVERLAY, DO_COARSE, DO_PARTIAL, DO_FULL } action;

static int overlay_on(const vl_kiosk *k)
{
    return k->cfg.overlay;
}

static int recent(const vl_kiosk *k, uint64_t t_us, uint64_t now_us)
{
    return t_us != NONE && now_us < t_us + (uint64_t)(k->cfg.idle_ms * 1000);
}

/* A knob turning makes coarse frames; slices alone make partial refined frames (coarse
 * ones only when even those miss the budget), and a coarse frame is followed by the
 * refined one once knobs (and slices that needed coarse frames) are idle. */
static action decide(vl_kiosk *k, uint64_t now_us, int *level)
{
    int active = recent(k, k->last_input_us, now_us);
    int full_fits = k->full_ms >= 0 && k->full_ms + k->flush_ms <= k->cfg.frame_budget_ms;
    int coarse_ok = k->cfg.coarse && active && !full_fits && k->full_ms >= 0;
    if (k->showing == SHOWN_NONE)
        return DO_FULL;
    int pouring = k->cfg.coarse && !full_fits && k->full_ms >= 0 &&
                  recent(k, k->prev_slice_us, now_us);
    if (k->changes || (k->slices_pending && k->showing == SHOWN_COARSE)) {
        if (coarse_ok || (!k->changes && pouring && k->coarse_for_slices)) {
            k->coarse_for_slices = !coarse_ok;
            *level = choose_level(k);
            return DO_COARSE;
        }
        return DO_FULL;
    }
    if (k->slices_pending)
        return DO_PARTIAL; /* may turn coarse once the tiles are counted */
    if (k->showing == SHOWN_COARSE && !active && !recent(k, k->last_slice_us, now_us))
        return DO_FULL;
    return k->overlay_dirty && overlay_on(k) ? DO_OVERLAY : DO_NOTHING;
}

static void update_rates(vl_kiosk *k, uint64_t now_us)
{
    if (now_us - k->rate_start_us < 1000000)
        return;
    double s = (double)(now_us - k->rate_start_us) / 1e6;
    k->st.frame_hz = (double)k->rate_frames / s;
    k->st.slice_hz = (double)k->rate_slices / s;
    k->rate_frames = k->rate_slices = 0;
    k->rate_start_us = now_us;
}

int vl_kiosk_update(vl_kiosk *k, uint64_t now_us, uint64_t *took_us)
{
    *took_us = 0;
    k->c.updates++;
    if (!k->started) {
        k->started = 1;
        k->origin_us = k->rate_start_us = now_us;
    }
    commit_slices(k, now_us);
    poll_devices(k, now_us);
    if (k->changes) {
        k->c.param_changes++;
        /* idleness counts from when a change is seen: an event that waited for a long
         * frame is input as fresh as one that did not */
        if (k->last_input_us == NONE || now_us > k->last_input_us)
            k->last_input_us = now_us;
    }
    apply_changes(k);
    if (k->st.param && (double)(now_us - k->st.param_us) >= k->cfg.overlay_seconds * 1e6 &&
        k->st.param_us != NONE) {
        k->st.param_us = NONE; /* its line has expired: draw once more without it */
        k->st.param = NULL;
        k->overlay_dirty = 1;
    }
    int level = 0;
    action a = decide(k, now_us, &level);
    if (a == DO_NOTHING)
        return 0;
    uint64_t t0 = vl_fw_now_us();
    vl_frame_kind kind = VL_FRAME_REFINED;
    int rc = VL_OK;
    if (a == DO_PARTIAL) {
        rc = prepare_scene(k, &k->scene, 1);
        if (!rc) {
            /* the prepare (bricks, cover) is paid whatever the share of tiles */
            double prep_ms = (double)(vl_fw_now_us() - t0) / 1e3;
            uint32_t n = touched_tiles(k), total = vl_renderer_tile_count(k->renderer);
            double est = prep_ms + k->full_ms * n / (total ? total : 1);
            int active = recent(k, k->last_input_us, now_us) || recent(k, k->prev_slice_us, now_us);
            if (k->cfg.coarse && active && est + k->flush_ms > k->cfg.frame_budget_ms) {
                a = DO_COARSE;
                k->coarse_for_slices = 1;
                level = choose_level(k);
            } else {
                run_tiles(k, k->frame, k->touched, 1);
                k->c.partial_frames++;
            }
        }
    }
    if (!rc && a == DO_COARSE) {
        rc = render_coarse(k, level);
        kind = VL_FRAME_COARSE;
    } else if (!rc && a == DO_FULL) {
        rc = prepare_scene(k, &k->scene, 1);
        /* a full frame that misses the budget gives way to input that comes meanwhile:
         * the coarse frame for it is due within the budget */
        int abortable = k->cfg.coarse && k->showing != SHOWN_NONE && k->full_ms >= 0 &&
                        k->full_ms + k->flush_ms > k->cfg.frame_budget_ms;
        if (!rc &&
            run_tiles_abortable(k, k->frame, NULL, k->showing != SHOWN_NONE, abortable, t0)) {
            k->c.aborted_frames++;
            *took_us = vl_fw_now_us() - t0;
            return 0;
        }
        if (k->showing == SHOWN_NONE)
            memset(k->dirty, 1, (size_t)k->grid_w * k->grid_h);
    }
    if (rc) {
        char msg[200];
        snprintf(msg, sizeof msg, "render: cannot prepare the frame: %s", vl_strerror(rc));
        log_limited(k, LOG_PREPARE, now_us, msg);
        k->changes = 0;
        k->slices_pending = 0;
        return 0;
    }
    if (a != DO_OVERLAY) {
        check_black(k);
        k->showing = kind == VL_FRAME_COARSE ? SHOWN_COARSE : SHOWN_REFINED;
    }
    uint64_t render_end = vl_fw_now_us();
    double render_ms = (double)(render_end - t0) / 1e3;
    if (a == DO_FULL)
        measured(&k->full_ms, render_ms);
    else if (a == DO_COARSE)
        measured(&k->level_ms[level], render_ms);
    k->level = level;
    int display_rc;
    update_rates(k, now_us);
    uint32_t tiles = flush_dirty(k, now_us + (render_end - t0), &display_rc);
    uint64_t took = vl_fw_now_us() - t0;
    measured(&k->flush_ms, (double)(t0 + took - render_end) / 1e3);
    *took_us = took;
    k->overlay_dirty = 0;
    vl_kiosk_frame f = {k->c.frames, now_us + took, kind, render_ms, tiles, 0, 0};
    if (a != DO_OVERLAY && k->cause_us != NONE) {
        f.has_latency = 1;
        f.latency_ms = (double)(now_us + took - k->cause_us) / 1e3;
        if (f.latency_ms > k->cfg.frame_budget_ms)
            k->c.late_frames++;
    }
    if (a != DO_OVERLAY) {
        k->cause_us = NONE;
        k->changes = 0;
        k->slices_pending = 0;
    }
    k->c.frames++;
    k->rate_frames++;
    k->c.tiles_flushed += tiles;
    k->c.coarse_frames += kind == VL_FRAME_COARSE;
    k->c.refined_frames += kind == VL_FRAME_REFINED;
    k->c.render_us_sum += took;
    if (took > k->c.render_us_max)
        k->c.render_us_max = took;
    if (display_rc) {
        char msg[400];
        snprintf(msg, sizeof msg, "display: %s", vl_display_error(k->parts.display));
        k->c.display_errors++;
        log_limited(k, LOG_DISPLAY, now_us, msg);
    } else {
        log_cleared(k, LOG_DISPLAY, "display: frames are taken again");
    }
    if (k->parts.inbox)
        vl_slice_inbox_frame_shown(k->parts.inbox, now_us + took);
    if (k->cfg.on_frame)
        k->cfg.on_frame(k->cfg.frame_user, &f);
    /* after the first full frame (not counted in its time): the levels' times, unless
     * the full frame fits the budget anyway */
    if (!k->calibrated && k->cfg.coarse && a == DO_FULL &&
        k->full_ms + k->flush_ms > k->cfg.frame_budget_ms)
        calibrate(k);
    return 1;
}

uint64_t vl_kiosk_deadline(const vl_kiosk *k)
{
    uint64_t d = NONE;
    if (k->showing == SHOWN_COARSE) {
        uint64_t last = k->last_input_us;
        if (k->last_slice_us != NONE && (last == NONE || k->last_slice_us > last))
            last = k->last_slice_us;
        if (last != NONE)
            d = last + (uint64_t)(k->cfg.idle_ms * 1000);
    }
    if (overlay_on(k) && k->st.param && k->st.param_us != NONE) {
        uint64_t e = k->st.param_us + (uint64_t)(k->cfg.overlay_seconds * 1e6);
        d = e < d ? e : d;
    }
    if (!k->cfg.virtual_clock) {
        if (k->hid) {
            uint64_t h = vl_knobs_hid_next_scan_us(k->hid);
            d = h < d ? h : d;
        }
        if (!k->gpio && k->knob_cfg.n_encoders)
            d = k->gpio_next_try_us < d ? k->gpio_next_try_us : d;
    }
    return d;
}

vl_kiosk_counters vl_kiosk_get_counters(const vl_kiosk *k)
{
    return k->c;
}
const vl_knob_params *vl_kiosk_params(const vl_kiosk *k)
{
    return &k->map.p;
}
const vl_scene *vl_kiosk_scene(const vl_kiosk *k)
{
    return &k->scene;
}
vl_kiosk_status vl_kiosk_get_status(const vl_kiosk *k)
{
    return k->st;
}

void vl_kiosk_coarse_choice(const vl_kiosk *k, double *step_factor, uint32_t *res_divisor)
{
    *step_factor = levels[k->level].step_factor;
    *res_divisor = levels[k->level].divisor;
}
