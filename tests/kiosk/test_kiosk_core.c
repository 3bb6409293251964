/* The kiosk's frames against the renderer's: a slice update re-renders only the tiles its
 * rays cross and gives the pixels of a full render; a knob turn under a small budget gives
 * a coarse frame, then after idle_ms the full-quality frame of the mapped scene, byte for
 * byte; only changed tiles are flushed; the overlay's lines say what they must.
 * usage: test_kiosk_core SOURCE_DIR */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "display_driver.h"
#include "kiosk.h"
#include "vl_error.h"
#include "vl_io.h"

static int fails;
#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fails++;                                                                               \
            printf("FAIL %s:%d: ", __FILE__, __LINE__);                                            \
            printf(__VA_ARGS__);                                                                   \
            printf("\n");                                                                          \
        }                                                                                          \
    } while (0)

/* ---- a display driver in memory: its one buffer is the screen, of the frame's size ---- */
typedef struct {
    vl_display *d;
    uint8_t *px; /* the screen's pixels, width x bytes per pixel a line */
} mem_display;

static struct {
    uint32_t width, height;
    vl_format format;
    uint8_t *px;
} mem_next; /* what mem_open gives the display it opens */

static int mem_back_buffer(vl_display *d, uint8_t **pixels, size_t *pitch)
{
    *pixels = d->drv;
    *pitch = (size_t)d->screen_width * vl_format_bytes_per_pixel(d->format);
    return 0;
}
static int mem_present(vl_display *d)
{
    (void)d;
    return 0;
}
static void mem_destroy(vl_display *d)
{
    (void)d;
}
static const vl_display_ops mem_ops = {mem_back_buffer, mem_present, mem_destroy};

static int mem_open(vl_display *d, const char *arg, const vl_display_options *o, char *err,
                    size_t err_len)
{
    (void)arg, (void)o, (void)err, (void)err_len;
    d->ops = &mem_ops;
    d->drv = mem_next.px;
    d->screen_width = mem_next.width;
    d->screen_height = mem_next.height;
    d->format = mem_next.format;
    d->buffers = 1;
    return 0;
}

/* The screen of a frame of the scene's size and format; md->d NULL on failure. */
static void mem_display_open(mem_display *md, const vl_scene *s)
{
    char err[256];
    vl_display_options o;
    vl_display_options_default(&o);
    o.frame_width = s->render.width;
    o.frame_height = s->render.height;
    o.scene_format = s->render.format;
    mem_next.width = s->render.width;
    mem_next.height = s->render.height;
    mem_next.format = s->render.format;
    mem_next.px = md->px = calloc((size_t)s->render.width * s->render.height, 4);
    md->d = NULL;
    if (md->px && vl_display_open_driver(&md->d, mem_open, "", &o, err, sizeof err)) {
        printf("FAIL display: %s\n", err);
        md->d = NULL;
    }
}
static void mem_display_close(mem_display *md)
{
    vl_display_close(md->d);
    free(md->px);
    md->px = NULL;
}

/* ---- the frames the kiosk reports ---- */
typedef struct {
    vl_kiosk_frame last;
    int n;
} frames_seen;
static void on_frame(void *user, const vl_kiosk_frame *f)
{
    frames_seen *s = user;
    s->last = *f;
    s->n++;
}
static void quiet(void *user, const char *line)
{
    (void)user;
    (void)line;
}

/* The scene rendered from scratch by a renderer of its own, in format f. */
static uint8_t *full_render(const vl_volume *v, const vl_scene *s, vl_format f)
{
    vl_renderer *r;
    if (vl_renderer_create(&r, v, s->render.width, s->render.height))
        return NULL;
    uint8_t *px = malloc((size_t)s->render.width * s->render.height * 4);
    if (px && vl_renderer_prepare(r, s) == 0) {
        for (uint32_t t = 0; t < vl_renderer_tile_count(r); t++)
            vl_renderer_render_tile(r, t);
        vl_renderer_read_pixels(r, f, px, s->render.width * vl_format_bytes_per_pixel(f));
    }
    vl_renderer_destroy(r);
    return px;
}

typedef struct {
    vl_raw_volume raw;
    vl_volume *vol;
    vl_slice_inbox *inbox;
    vl_scene scene;
} world;

static int load_world(world *w, const char *src)
{
    char path[1024];
    vl_err e = {{0}};
    snprintf(path, sizeof path, "%s/scenes/headsq.scene", src);
    if (vl_scene_load(path, &w->scene, &e)) {
        printf("FAIL %s\n", e.msg);
        return -1;
    }
    snprintf(path, sizeof path, "%s/scenes", src);
    if (vl_volume_file_load(&w->scene.volume, path, &w->raw, &e)) {
        printf("FAIL %s\n", e.msg);
        return -1;
    }
    vl_value_map map = vl_value_map_for_range(w->raw.type, w->raw.data_min, w->raw.data_max);
    vl_slice_inbox_config ic = {w->raw.dims[0], w->raw.dims[1], w->raw.dims[2], w->raw.type, 0};
    if (vl_volume_create(&w->vol, w->raw.dims, w->raw.spacing, map) ||
        vl_volume_put_all(w->vol, w->raw.data, w->raw.type) ||
        vl_slice_inbox_create(&w->inbox, &ic))
        return -1;
    w->scene.render.width = 96;
    w->scene.render.height = 80;
    w->scene.render.tile = 16;
    w->scene.render.threads = 2;
    return 0;
}

static void close_world(world *w)
{
    vl_slice_inbox_destroy(w->inbox);
    vl_volume_destroy(w->vol);
    vl_raw_volume_free(&w->raw);
}

static vl_kiosk *make_kiosk(world *w, mem_display *md, frames_seen *fs, double budget_ms)
{
    memset(md, 0, sizeof *md);
    mem_display_open(md, &w->scene);
    if (!md->d)
        return NULL;
    vl_kiosk_config cfg;
    vl_kiosk_config_defaults(&cfg);
    cfg.log = quiet;
    cfg.on_frame = on_frame;
    cfg.frame_user = fs;
    cfg.frame_budget_ms = budget_ms;
    cfg.idle_ms = 50;
    cfg.virtual_clock = 1;
    cfg.overlay = 0; /* the screen is compared with a render */
    vl_kiosk_parts parts = {&w->scene, w->vol, w->inbox, md->d, NULL};
    vl_kiosk *k;
    char err[256];
    if (vl_kiosk_create(&k, &cfg, &parts, err, sizeof err)) {
        printf("FAIL kiosk: %s\n", err);
        return NULL;
    }
    return k;
}

static size_t frame_bytes(const vl_scene *s)
{
    return (size_t)s->render.width * s->render.height * vl_format_bytes_per_pixel(s->render.format);
}

/* Slices z0..z1 replaced by the same slices of the volume seen upside down (so they
 * change), offered through the inbox as a source would. */
static void replace_slices(world *w, uint32_t z0, uint32_t z1, uint64_t seq)
{
    size_t bps = w->raw.type == VL_U16 || w->raw.type == VL_S16 ? 2 : w->raw.type == VL_U8 ? 1 : 4;
    size_t slice = (size_t)w->raw.dims[0] * w->raw.dims[1] * bps;
    for (uint32_t z = z0; z <= z1; z++) {
        uint32_t from = w->raw.dims[2] - 1 - z;
        vl_slice_inbox_put(w->inbox, z, seq++, (const uint8_t *)w->raw.data + slice * from, slice,
                           0);
    }
}

/* A slice update in a view across the slices (azimuth az, elevation el, projection p). */
static void slice_update(const char *src, double az, double el, vl_projection p, int expect_fewer)
{
    world w;
    memset(&w, 0, sizeof w);
    if (load_world(&w, src))
        return;
    w.scene.camera.azimuth_deg = az;
    w.scene.camera.elevation_deg = el;
    w.scene.camera.projection = p;
    mem_display md;
    frames_seen fs = {{0}, 0};
    vl_kiosk *k = make_kiosk(&w, &md, &fs, 1e6);
    uint64_t took;
    if (!k)
        goto out;
    CHECK(vl_kiosk_update(k, 0, &took) == 1, "first frame");
    uint64_t all = vl_kiosk_get_counters(k).tiles_flushed;
    replace_slices(&w, 40, 43, 1000);
    vl_kiosk_note_slices(k, 5000);
    CHECK(vl_kiosk_update(k, 10000, &took) == 1, "the slice update shows a frame");
    vl_kiosk_counters c = vl_kiosk_get_counters(k);
    CHECK(c.partial_frames == 1, "az %g: a partial frame (%llu)", az,
          (unsigned long long)c.partial_frames);
    uint64_t part = vl_kiosk_get_counters(k).tiles_flushed - all;
    CHECK(part > 0, "az %g: some tiles flushed", az);
    if (expect_fewer)
        CHECK(part < all, "az %g: only the tiles across the slices flushed (%llu of %llu)", az,
              (unsigned long long)part, (unsigned long long)all);
    CHECK(fs.last.kind == VL_FRAME_REFINED && fs.last.has_latency && fs.last.latency_ms >= 5.0,
          "az %g: refined, latency from the slices' arrival (%g ms)", az, fs.last.latency_ms);
    uint8_t *want = full_render(w.vol, &w.scene, w.scene.render.format);
    CHECK(want && !memcmp(want, md.px, frame_bytes(&w.scene)),
          "az %g el %g: the partial frame equals a full render", az, el);
    free(want);
    vl_kiosk_destroy(k);
out:
    mem_display_close(&md);
    close_world(&w);
}

static void coarse_then_refined(const char *src)
{
    world w;
    memset(&w, 0, sizeof w);
    if (load_world(&w, src))
        return;
    static vl_knob_config kc;
    char err[256];
    vl_knob_config_defaults(&kc);
    if (vl_knob_config_set(&kc, "knob.0=opacity_scale", err, sizeof err)) {
        printf("FAIL %s\n", err);
        return;
    }
    mem_display md;
    frames_seen fs = {{0}, 0};
    /* a budget no full frame meets: a turn must give a coarse frame */
    memset(&md, 0, sizeof md);
    mem_display_open(&md, &w.scene);
    if (!md.d)
        goto out;
    vl_kiosk_config cfg;
    vl_kiosk_config_defaults(&cfg);
    cfg.log = quiet;
    cfg.on_frame = on_frame;
    cfg.frame_user = &fs;
    cfg.frame_budget_ms = 0.001;
    cfg.idle_ms = 50;
    cfg.virtual_clock = 1;
    cfg.overlay = 0; /* the screen is compared with a render */
    vl_kiosk_parts parts = {&w.scene, w.vol, NULL, md.d, &kc};
    vl_kiosk *k;
    uint64_t took, t = 0;
    if (vl_kiosk_create(&k, &cfg, &parts, err, sizeof err)) {
        printf("FAIL kiosk: %s\n", err);
        goto out;
    }
    CHECK(vl_kiosk_update(k, t, &took) == 1 && fs.last.kind == VL_FRAME_REFINED, "first frame");
    t = 1000000;
    vl_knob_event e = {t, -1, 0, 0, VL_KNOB_TURN};
    vl_kiosk_inject(k, &e, 1);
    CHECK(vl_kiosk_update(k, t, &took) == 1 && fs.last.kind == VL_FRAME_COARSE,
          "a turn under a small budget gives a coarse frame");
    CHECK(fs.last.has_latency && fs.last.latency_ms * 1000 <= (double)took + 1,
          "its latency runs from the event (%g ms, took %llu us)", fs.last.latency_ms,
          (unsigned long long)took);
    t += took;
    double step;
    uint32_t div;
    vl_kiosk_coarse_choice(k, &step, &div);
    CHECK(step > 1 || div > 1, "the coarse frame is coarser (step x%g, 1/%u)", step, div);
    uint64_t deadline = vl_kiosk_deadline(k);
    CHECK(deadline == 1000000 + 50000, "the refined frame is due idle_ms after the turn (%llu)",
          (unsigned long long)deadline);
    CHECK(vl_kiosk_update(k, t, &took) == 0 || deadline <= t, "nothing before the deadline");
    CHECK(vl_kiosk_update(k, deadline, &took) == 1 && fs.last.kind == VL_FRAME_REFINED &&
              !fs.last.has_latency,
          "the refined frame after idle_ms, caused by nothing new");
    uint8_t *want = full_render(w.vol, vl_kiosk_scene(k), w.scene.render.format);
    CHECK(want && !memcmp(want, md.px, frame_bytes(&w.scene)),
          "the refined frame equals a full render of the mapped scene");
    uint8_t *start = full_render(w.vol, &w.scene, w.scene.render.format);
    CHECK(start && memcmp(start, md.px, frame_bytes(&w.scene)),
          "and differs from the unturned scene");
    free(want);
    free(start);
    /* nothing changed: no frame, nothing flushed */
    uint64_t before = vl_kiosk_get_counters(k).tiles_flushed;
    CHECK(vl_kiosk_update(k, deadline + 10000000, &took) == 0 &&
              vl_kiosk_get_counters(k).tiles_flushed == before,
          "an idle update shows nothing");
    vl_kiosk_destroy(k);
out:
    mem_display_close(&md);
    close_world(&w);
}

static void overlay_lines(void)
{
    char l[VL_OVERLAY_MAX_LINES][VL_OVERLAY_LINE_MAX];
    vl_kiosk_status st;
    memset(&st, 0, sizeof st);
    st.param = "opacity_scale";
    st.value = 0.75;
    st.param_us = 1000000;
    st.overlay_seconds = 2;
    st.source = VL_SOURCE_LIVE;
    st.frame_hz = 12.5;
    st.slice_hz = 30;
    int n = vl_kiosk_overlay_lines(&st, 2500000, l);
    CHECK(n == 3 && !strcmp(l[0], "opacity_scale 0.75") && !strcmp(l[1], "source: live") &&
              !strcmp(l[2], "12.5 frames/s 30.0 slices/s"),
          "live, knob shown: %d '%s' '%s' '%s'", n, l[0], l[1], l[2]);
    n = vl_kiosk_overlay_lines(&st, 3000000, l);
    CHECK(n == 2 && !strcmp(l[0], "source: live"), "the knob's line gone after overlay_seconds");
    st.source = VL_SOURCE_STALLED;
    st.source_since_us = 4200000;
    n = vl_kiosk_overlay_lines(&st, 9000000, l);
    CHECK(n == 2 && !strcmp(l[0], "source: stalled since 4.2 s"), "stalled: '%s'", l[0]);
    st.source = VL_SOURCE_WAITING;
    n = vl_kiosk_overlay_lines(&st, 9000000, l);
    CHECK(!strcmp(l[0], "source: waiting for the device"), "waiting: '%s'", l[0]);
    st.source = VL_SOURCE_LOST;
    st.black = 1;
    st.data_min = 0;
    st.data_max = 255;
    st.visible_min = 900;
    st.visible_max = 3000;
    n = vl_kiosk_overlay_lines(&st, 9000000, l);
    CHECK(n == 3 && !strcmp(l[0], "source: device lost, retrying") &&
              !strcmp(l[2], "black: data 0..255, visible 900..3000"),
          "lost, black: '%s' '%s'", l[0], l[2]);
}

/* A transfer function that shows nothing of the data's range sets the black warning. */
static void black_warning(const char *src)
{
    world w;
    memset(&w, 0, sizeof w);
    if (load_world(&w, src))
        return;
    mem_display md;
    frames_seen fs = {{0}, 0};
    double top = w.raw.data_max;
    vl_scene_transfer *tf = &w.scene.transfer;
    tf->n_points = 2;
    tf->points[0] = (vl_tf_point){top + 10, 0, 0, 0, 0};
    tf->points[1] = (vl_tf_point){top + 20, 1, 1, 1, 0.5};
    vl_kiosk *k = make_kiosk(&w, &md, &fs, 1e6);
    uint64_t took;
    if (k) {
        vl_kiosk_update(k, 0, &took);
        vl_kiosk_status st = vl_kiosk_get_status(k);
        CHECK(st.black && st.visible_min == top + 10 && st.data_max <= top + 1e-9,
              "black: data ..%g, visible from %g", st.data_max, st.visible_min);
        vl_kiosk_destroy(k);
    }
    mem_display_close(&md);
    close_world(&w);
    memset(&w, 0, sizeof w);
    if (load_world(&w, src) || !(k = make_kiosk(&w, &md, &fs, 1e6)))
        return;
    vl_kiosk_update(k, 0, &took);
    CHECK(!vl_kiosk_get_status(k).black, "the bundled scene is not black");
    vl_kiosk_destroy(k);
    mem_display_close(&md);
    close_world(&w);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_kiosk_core SOURCE_DIR\n");
        return 2;
    }
    slice_update(argv[1], 90, 0, VL_ORTHOGRAPHIC, 1);
    slice_update(argv[1], 0, -90, VL_ORTHOGRAPHIC, 1);
    slice_update(argv[1], 60, 25, VL_PERSPECTIVE, 0);
    slice_update(argv[1], 0, 0, VL_ORTHOGRAPHIC, 0);
    coarse_then_refined(argv[1]);
    overlay_lines();
    black_warning(argv[1]);
    printf("%d failure(s)\n", fails);
    return fails != 0;
}
