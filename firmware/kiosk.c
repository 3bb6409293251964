/* The kiosk loop: commit slices, feed knob events to the mapping, render and flush tiles
 * only when something changed, and keep going through device errors. */
#define _DEFAULT_SOURCE
#include <pthread.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "kiosk.h"
#include "knobs_dev.h"
#include "vl_error.h"

#define MAX_THREADS 64
#define MAX_EVENTS 64

/* Errors that may stand for a while; each is logged once, then rate-limited. */
typedef enum { LOG_SOURCE, LOG_COMMIT, LOG_HID, LOG_GPIO, LOG_PREPARE, LOG_DISPLAY, LOG_SITES } log_site;

typedef struct {
    uint64_t last_us;
    uint64_t repeats;       /* since the last line printed */
    int active;
} log_state;

struct vl_kiosk {
    vl_kiosk_config cfg;
    vl_kiosk_parts parts;
    vl_scene scene;         /* the scene under the mapping: what is rendered */
    vl_renderer *renderer;
    vl_knob_map map;
    vl_knob_config knob_cfg;
    vl_knobs_hid *hid;
    vl_knobs_gpio *gpio;
    uint64_t gpio_next_try_us;
    uint8_t *tile_buf;      /* one tile at a time, rows packed */
    int source_done, rendered_once;
    vl_kiosk_counters c;
    log_state logs[LOG_SITES];
};

static void log_stderr(void *user, const char *line)
{
    (void)user;
    fprintf(stderr, "voxlum kiosk: %s\n", line);
}

void vl_kiosk_config_defaults(vl_kiosk_config *c)
{
    memset(c, 0, sizeof *c);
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

/* Logs a standing error the first time, then at most every log_repeat_s. */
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
    k->scene = *parts->scene;
    if (parts->knobs)
        k->knob_cfg = *parts->knobs;
    else
        vl_knob_config_defaults(&k->knob_cfg);
    vl_knob_map_init(&k->map, &k->knob_cfg, &k->scene);
    vl_knob_map_take_changes(&k->map);
    const vl_scene_render *rs = &k->scene.render;
    int rc = vl_renderer_create(&k->renderer, parts->volume, rs->width, rs->height);
    if (rc) {
        snprintf(err, err_len, "kiosk: cannot make a %ux%u renderer: %s", rs->width,
                 rs->height, vl_strerror(rc));
        goto fail;
    }
    /* room for any tile the renderer's grid may give, in any display format */
    k->tile_buf = malloc((size_t)rs->width * rs->height * 4);
    if (!k->tile_buf) {
        snprintf(err, err_len, "kiosk: out of memory for %ux%u pixels", rs->width, rs->height);
        rc = VL_ERR_NOMEM;
        goto fail_renderer;
    }
    open_knobs(k);
    *out = k;
    return 0;

fail_renderer:
    vl_renderer_destroy(k->renderer);
fail:
    free(k);
    return rc;
}

void vl_kiosk_destroy(vl_kiosk *k)
{
    if (!k)
        return;
    vl_knobs_gpio_destroy(k->gpio);
    vl_knobs_hid_destroy(k->hid);
    free(k->tile_buf);
    vl_renderer_destroy(k->renderer);
    free(k);
}

static void pump_sources(vl_kiosk *k, uint64_t now_us)
{
    vl_kiosk_parts *p = &k->parts;
    if (p->file_source && !k->source_done) {
        int rc = vl_file_source_pump(p->file_source, p->inbox, now_us);
        if (rc == VL_ERR_NO_DATA) {
            k->source_done = 1;
            say(k, "source: the file has sent its last slice; showing what arrived");
        } else if (rc < 0) {
            char msg[400];
            snprintf(msg, sizeof msg, "source: %s", vl_file_source_last_error(p->file_source));
            log_limited(k, LOG_SOURCE, now_us, msg);
        }
    }
    if (p->v4l2_source)
        vl_v4l2_source_poll(p->v4l2_source, 0);
}

/* Driver events, then the injected ones, through the mapping. Returns the change bits. */
static unsigned feed_knobs(vl_kiosk *k, const vl_knob_event *extra, int n_extra)
{
    vl_knob_event ev[MAX_EVENTS];
    uint64_t dev_now = vl_knobs_now_us();
    int n = 0;
    if (k->hid) {
        char note[256];
        n += vl_knobs_hid_poll(k->hid, dev_now, ev, MAX_EVENTS);
        while (vl_knobs_hid_notice(k->hid, note, sizeof note)) {
            say(k, "knobs: hid %s", note);
            k->logs[LOG_HID].active = 0;
        }
    }
    if (!k->gpio && k->knob_cfg.n_encoders && dev_now >= k->gpio_next_try_us)
        open_gpio(k, dev_now);
    if (k->gpio)
        n += vl_knobs_gpio_poll(k->gpio, dev_now, ev + n, MAX_EVENTS - n, NULL);
    for (int i = 0; i < n; i++)
        vl_knob_map_feed(&k->map, &ev[i]);
    for (int i = 0; i < n_extra; i++)
        vl_knob_map_feed(&k->map, &extra[i]);
    k->c.knob_events += (uint64_t)n + (uint64_t)n_extra;
    return vl_knob_map_take_changes(&k->map);
}

typedef struct {
    vl_renderer *r;
    uint32_t tiles;
    atomic_uint next;
} tile_job;

static void *tile_worker(void *arg)
{
    tile_job *job = arg;
    for (;;) {
        uint32_t t = atomic_fetch_add(&job->next, 1);
        if (t >= job->tiles)
            break;
        vl_renderer_render_tile(job->r, t);
    }
    return NULL;
}

static void render_tiles(vl_kiosk *k)
{
    tile_job job;
    job.r = k->renderer;
    job.tiles = vl_renderer_tile_count(k->renderer);
    atomic_init(&job.next, 0);
    uint32_t threads = k->cfg.threads ? k->cfg.threads : k->scene.render.threads;
    if (!threads) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        threads = n < 1 ? 1 : (uint32_t)n;
    }
    if (threads > MAX_THREADS)
        threads = MAX_THREADS;
    if (threads > job.tiles)
        threads = job.tiles ? job.tiles : 1;
    pthread_t tid[MAX_THREADS];
    uint32_t started = 0;
    /* a thread that cannot start leaves its share to the others */
    for (uint32_t i = 1; i < threads; i++)
        if (!pthread_create(&tid[started], NULL, tile_worker, &job))
            started++;
    tile_worker(&job);
    for (uint32_t i = 0; i < started; i++)
        pthread_join(tid[i], NULL);
}

/* Converts and flushes every tile, then ends the frame. 0, or the first display error. */
static int flush_tiles(vl_kiosk *k)
{
    vl_display *d = k->parts.display;
    vl_format f = vl_display_format(d);
    uint32_t n = vl_renderer_tile_count(k->renderer);
    int rc = 0;
    for (uint32_t t = 0; t < n; t++) {
        vl_area a = vl_renderer_tile_area(k->renderer, t);
        size_t stride = (size_t)a.width * vl_format_bytes_per_pixel(f);
        vl_renderer_tile_pixels(k->renderer, t, f, k->tile_buf, stride);
        int frc = vl_display_flush(d, &a, k->tile_buf, stride);
        if (frc && !rc)
            rc = frc;
    }
    int drc = vl_display_frame_done(d);
    return rc ? rc : drc;
}

int vl_kiosk_step(vl_kiosk *k, uint64_t now_us, const vl_knob_event *extra, int n_extra)
{
    vl_kiosk_parts *p = &k->parts;
    k->c.steps++;
    int committed = 0;
    if (p->inbox) {
        pump_sources(k, now_us);
        committed = vl_slice_inbox_commit(p->inbox, p->volume);
        if (committed < 0) {
            log_limited(k, LOG_COMMIT, now_us, "source: a slice did not fit the volume (dropped)");
            committed = 0;
        }
    }
    unsigned changes = feed_knobs(k, extra, n_extra);
    /* Only what changed is taken over: an untouched camera stays exactly the scene's. */
    if (changes & VL_KNOB_CHANGED_TF)
        vl_knob_map_transfer(&k->map, &k->scene.transfer);
    if (changes & VL_KNOB_CHANGED_CAMERA) {
        k->scene.camera.azimuth_deg = k->map.p.azimuth_deg;
        k->scene.camera.elevation_deg = k->map.p.elevation_deg;
    }
    if (changes)
        k->c.param_changes++;
    if (k->rendered_once && !committed && !changes && !k->cfg.always_render) {
        k->c.frames_skipped++;
        return 0;
    }
    uint64_t t0 = vl_knobs_now_us();
    int rc = vl_renderer_prepare(k->renderer, &k->scene);
    if (rc) {
        char msg[200];
        snprintf(msg, sizeof msg, "render: cannot prepare the frame: %s", vl_strerror(rc));
        log_limited(k, LOG_PREPARE, now_us, msg);
        return 0;
    }
    render_tiles(k);
    rc = flush_tiles(k);
    uint64_t took = vl_knobs_now_us() - t0;
    k->rendered_once = 1;
    k->c.frames++;
    k->c.slices_shown += (uint64_t)committed;
    k->c.render_us_sum += took;
    if (took > k->c.render_us_max)
        k->c.render_us_max = took;
    if (rc) {
        char msg[400];
        snprintf(msg, sizeof msg, "display: %s", vl_display_error(p->display));
        k->c.display_errors++;
        log_limited(k, LOG_DISPLAY, now_us, msg);
    } else {
        log_cleared(k, LOG_DISPLAY, "display: frames are taken again");
    }
    if (p->inbox)
        vl_slice_inbox_frame_shown(p->inbox, now_us + took);
    return 1;
}

int vl_kiosk_source_done(const vl_kiosk *k) { return k->source_done; }
vl_kiosk_counters vl_kiosk_get_counters(const vl_kiosk *k) { return k->c; }
const vl_knob_params *vl_kiosk_params(const vl_kiosk *k) { return &k->map.p; }
const vl_scene *vl_kiosk_scene(const vl_kiosk *k) { return &k->scene; }
