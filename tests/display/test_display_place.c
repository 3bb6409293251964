/* The display's placement and frame bookkeeping, on a screen in memory: where each fit rule
 * puts a frame, that a frame which does not fit is refused with both sizes named, that
 * the screen shows exactly the frame (scaled) and black around it after any sequence of
 * partial flushes, with one buffer and with two flipped, in every pixel format, and that
 * a snapshot holds the frame. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "display_driver.h"
#include "overlay.h"
#include "vl_error.h"
#include "vl_io.h"
#include "../stream/stream_test.h"

/* ---- a screen in memory: one or two buffers, `shown` is the one on screen ---- */
typedef struct {
    uint32_t w, h;
    vl_format format;
    int buffers;
    uint8_t *buf[2];
    int back, shown;
    int presents;
} mem_screen;

static mem_screen g_mem; /* the next open's screen */

static int mem_back(vl_display *d, uint8_t **px, size_t *pitch)
{
    mem_screen *m = d->drv;
    *px = m->buf[m->back];
    *pitch = (size_t)m->w * vl_format_bytes_per_pixel(m->format);
    return 0;
}

static int mem_present(vl_display *d)
{
    mem_screen *m = d->drv;
    m->shown = m->back;
    if (m->buffers == 2)
        m->back ^= 1;
    m->presents++;
    return 0;
}

static void mem_destroy(vl_display *d)
{
    mem_screen *m = d->drv;
    free(m->buf[0]);
    free(m->buf[1]);
}

static const vl_display_ops mem_ops = {mem_back, mem_present, mem_destroy};

static int mem_open(vl_display *d, const char *arg, const vl_display_options *o, char *err,
                    size_t err_len)
{
    (void)arg, (void)o, (void)err, (void)err_len;
    mem_screen *m = &g_mem;
    size_t bytes = (size_t)m->w * m->h * vl_format_bytes_per_pixel(m->format);
    m->buf[0] = calloc(1, bytes);
    m->buf[1] = m->buffers == 2 ? calloc(1, bytes) : NULL;
    m->back = 0;
    m->shown = 0;
    m->presents = 0;
    d->ops = &mem_ops;
    d->drv = m;
    d->screen_width = m->w;
    d->screen_height = m->h;
    d->format = m->format;
    d->buffers = m->buffers;
    return 0;
}

static int open_mem(vl_display **d, uint32_t sw, uint32_t sh, vl_format f, int buffers, uint32_t fw,
                    uint32_t fh, vl_display_fit fit, char *err, size_t len)
{
    g_mem = (mem_screen){sw, sh, f, buffers, {NULL, NULL}, 0, 0, 0};
    vl_display_options o;
    vl_display_options_default(&o);
    o.frame_width = fw;
    o.frame_height = fh;
    o.fit = fit;
    return vl_display_open_driver(d, mem_open, "", &o, err, len);
}

static int area_is(vl_area a, uint32_t x, uint32_t y, uint32_t w, uint32_t h)
{
    return a.x == x && a.y == y && a.width == w && a.height == h;
}

/* ---- where each rule puts the frame ---- */
static void check_place(uint32_t sw, uint32_t sh, uint32_t fw, uint32_t fh, vl_display_fit fit,
                        uint32_t x, uint32_t y, uint32_t w, uint32_t h)
{
    vl_display *d;
    char err[256] = "";
    int rc = open_mem(&d, sw, sh, VL_RGB565, 1, fw, fh, fit, err, sizeof err);
    CHECK(rc == 0, "%ux%u on %ux%u: %s", fw, fh, sw, sh, err);
    if (rc)
        return;
    vl_area p = vl_display_placement(d);
    CHECK(area_is(p, x, y, w, h),
          "%ux%u on %ux%u fit %d: placed %ux%u at (%u,%u), expected "
          "%ux%u at (%u,%u)",
          fw, fh, sw, sh, (int)fit, p.width, p.height, p.x, p.y, w, h, x, y);
    vl_display_close(d);
}

static void test_rules(void)
{
    /* 256x256 on an 800x480 panel: centred, no longer in the corner */
    check_place(800, 480, 256, 256, VL_FIT_INTEGER, 272, 112, 256, 256);
    check_place(800, 480, 100, 60, VL_FIT_INTEGER, 0, 0, 800, 480);     /* x8 both ways */
    check_place(800, 480, 120, 100, VL_FIT_INTEGER, 160, 40, 480, 400); /* x4, height */
    check_place(801, 481, 100, 60, VL_FIT_INTEGER, 0, 0, 800, 480);     /* odd margins */
    check_place(800, 480, 100, 60, VL_FIT_CENTRE, 350, 210, 100, 60);
    check_place(800, 480, 256, 256, VL_FIT_LETTERBOX, 160, 0, 480, 480);
    check_place(800, 480, 1024, 768, VL_FIT_LETTERBOX, 80, 0, 640, 480);  /* scaled down */
    check_place(800, 480, 1600, 480, VL_FIT_LETTERBOX, 0, 120, 800, 240); /* width limits */
    check_place(800, 480, 800, 480, VL_FIT_CENTRE, 0, 0, 800, 480);
}

static void test_too_large(void)
{
    const vl_display_fit fits[2] = {VL_FIT_INTEGER, VL_FIT_CENTRE};
    for (int i = 0; i < 2; i++) {
        vl_display *d = NULL;
        char err[256] = "";
        int rc = open_mem(&d, 800, 480, VL_RGB565, 1, 1024, 600, fits[i], err, sizeof err);
        CHECK(rc == VL_ERR_ARG && !d, "a 1024x600 frame on 800x480 fit %d: rc %d", i, rc);
        CHECK(strstr(err, "1024x600") && strstr(err, "800x480"),
              "the error names both "
              "sizes: %s",
              err);
        vl_display_close(d);
    }
    /* one side too large is enough to refuse */
    vl_display *d = NULL;
    char err[256] = "";
    int rc = open_mem(&d, 800, 480, VL_RGB565, 1, 640, 481, VL_FIT_INTEGER, err, sizeof err);
    CHECK(rc == VL_ERR_ARG, "640x481 on 800x480: rc %d", rc);
    vl_display_close(d);
}

static void test_follow(void)
{
    vl_display *d;
    char err[256] = "";
    CHECK(open_mem(&d, 800, 480, VL_XRGB8888, 2, 0, 0, VL_FIT_INTEGER, err, sizeof err) == 0, "%s",
          err);
    CHECK(vl_display_width(d) == 800 && vl_display_height(d) == 480, "0x0 follows: %ux%u",
          vl_display_width(d), vl_display_height(d));
    vl_display_close(d);
    CHECK(open_mem(&d, 800, 480, VL_XRGB8888, 2, 400, 0, VL_FIT_INTEGER, err, sizeof err) == 0,
          "%s", err);
    CHECK(vl_display_width(d) == 400 && vl_display_height(d) == 240,
          "400x0 keeps the "
          "screen's aspect: %ux%u",
          vl_display_width(d), vl_display_height(d));
    CHECK(area_is(vl_display_placement(d), 0, 0, 800, 480), "and is scaled x2");
    vl_display_close(d);
}

/* ---- the screen shows the frame, after any partial flushes ---- */

/* A pseudo-random byte stream, the same every run. */
static uint32_t rng = 12345;
static uint32_t next_rand(void)
{
    rng = rng * 1103515245u + 12345u;
    return rng >> 8;
}

/* Every screen pixel: the frame pixel the documented rule maps it to inside the
 * footprint, all bytes 0 outside. Returns the number of wrong pixels. */
static long compare_screen(const vl_display *d, const uint8_t *frame, const uint8_t *screen)
{
    size_t bpp = vl_format_bytes_per_pixel(vl_display_format(d));
    uint32_t sw = vl_display_screen_width(d), sh = vl_display_screen_height(d);
    uint32_t fw = vl_display_width(d), fh = vl_display_height(d);
    vl_area p = vl_display_placement(d);
    static const uint8_t black[4];
    long wrong = 0;
    for (uint32_t y = 0; y < sh; y++) {
        for (uint32_t x = 0; x < sw; x++) {
            const uint8_t *want = black;
            if (x >= p.x && x < p.x + p.width && y >= p.y && y < p.y + p.height) {
                uint64_t fx = (uint64_t)(x - p.x) * fw / p.width;
                uint64_t fy = (uint64_t)(y - p.y) * fh / p.height;
                want = frame + (fy * fw + fx) * bpp;
            }
            if (memcmp(screen + ((size_t)y * sw + x) * bpp, want, bpp))
                wrong++;
        }
    }
    return wrong;
}

static void run_frames(uint32_t sw, uint32_t sh, vl_format f, int buffers, uint32_t fw, uint32_t fh,
                       vl_display_fit fit)
{
    vl_display *d;
    char err[256] = "";
    if (open_mem(&d, sw, sh, f, buffers, fw, fh, fit, err, sizeof err)) {
        CHECK(0, "open: %s", err);
        return;
    }
    size_t bpp = vl_format_bytes_per_pixel(f);
    uint8_t *frame = calloc((size_t)fw * fh, bpp);       /* what the test flushed */
    uint8_t *tile = malloc(((size_t)fw * bpp + 3) * fh); /* tiles at a wider stride */
    for (int n = 0; n < 12; n++) {
        /* a few tiles of random size and place; some frames flush nothing */
        int tiles = (int)(next_rand() % 4);
        for (int t = 0; t < tiles; t++) {
            vl_area a;
            a.width = 1 + next_rand() % fw;
            a.height = 1 + next_rand() % fh;
            a.x = next_rand() % (fw - a.width + 1);
            a.y = next_rand() % (fh - a.height + 1);
            size_t stride = (size_t)a.width * bpp + 3; /* a stride wider than the tile */
            for (uint32_t r = 0; r < a.height; r++)
                for (size_t b = 0; b < (size_t)a.width * bpp; b++) {
                    uint8_t v = (uint8_t)(1 + next_rand() % 255);
                    tile[r * stride + b] = v;
                    frame[((size_t)(a.y + r) * fw + a.x) * bpp + b] = v;
                }
            CHECK(vl_display_flush(d, &a, tile, stride) == 0, "flush: %s", vl_display_error(d));
        }
        CHECK(vl_display_frame_done(d) == 0, "frame_done: %s", vl_display_error(d));
        long wrong = compare_screen(d, frame, g_mem.buf[g_mem.shown]);
        CHECK(wrong == 0,
              "%ux%u bpp %zu on %ux%u, %d buffers, fit %d, frame %d: %ld screen "
              "pixels differ from the frame's placement",
              fw, fh, bpp, sw, sh, buffers, (int)fit, n, wrong);
    }
    CHECK(g_mem.presents == 12, "every frame_done presents: %d", g_mem.presents);
    vl_area outside = {fw - 2, 0, 3, 1};
    CHECK(vl_display_flush(d, &outside, tile, 3 * bpp) == VL_ERR_ARG,
          "a tile past the "
          "frame's right edge is refused");
    CHECK(strstr(vl_display_error(d), "outside"), "and said so: %s", vl_display_error(d));
    free(frame);
    free(tile);
    vl_display_close(d);
}

static void test_frames(void)
{
    const vl_format formats[4] = {VL_GREY8, VL_RGB888, VL_RGB565, VL_XRGB8888};
    for (int i = 0; i < 4; i++)
        for (int b = 1; b <= 2; b++) {
            run_frames(64, 40, formats[i], b, 20, 12, VL_FIT_INTEGER);   /* x3, margins */
            run_frames(64, 40, formats[i], b, 23, 17, VL_FIT_LETTERBOX); /* non-integer */
            run_frames(64, 40, formats[i], b, 70, 30, VL_FIT_LETTERBOX); /* scaled down */
            run_frames(64, 40, formats[i], b, 63, 39, VL_FIT_CENTRE);
        }
}

/* The screen expected: the frame placed (black around), then the overlay's lines drawn
 * at the footprint's corner as vl_overlay_draw draws them on any buffer. */
static void expected_screen(const vl_display *d, const uint8_t *frame, const char *const *lines,
                            int n, uint8_t *out)
{
    size_t bpp = vl_format_bytes_per_pixel(vl_display_format(d));
    uint32_t sw = vl_display_screen_width(d), sh = vl_display_screen_height(d);
    uint32_t fw = vl_display_width(d), fh = vl_display_height(d);
    vl_area p = vl_display_placement(d);
    memset(out, 0, (size_t)sw * sh * bpp);
    for (uint32_t y = p.y; y < p.y + p.height; y++)
        for (uint32_t x = p.x; x < p.x + p.width; x++) {
            uint64_t fx = (uint64_t)(x - p.x) * fw / p.width;
            uint64_t fy = (uint64_t)(y - p.y) * fh / p.height;
            memcpy(out + ((size_t)y * sw + x) * bpp, frame + (fy * fw + fx) * bpp, bpp);
        }
    vl_overlay_draw(out + ((size_t)p.y * sw + p.x) * bpp, p.width, p.height, (size_t)sw * bpp,
                    vl_display_format(d), lines, n);
}

/* The overlay comes, changes, shrinks and goes over frames that change under it: each
 * buffer shown must hold exactly the frame and the current overlay, no remnant. */
static void test_overlay(int buffers, vl_format f)
{
    vl_display *d;
    char err[256] = "";
    if (open_mem(&d, 700, 500, f, buffers, 300, 200, VL_FIT_INTEGER, err, sizeof err)) {
        CHECK(0, "open: %s", err);
        return;
    }
    size_t bpp = vl_format_bytes_per_pixel(f);
    uint8_t *frame = calloc(300 * 200, bpp), *want = malloc(700 * 500 * bpp);
    const char *texts[6][2] = {{"opacity 0.50", "live 30 fps"},
                               {"window 40..200", NULL},
                               {"x", NULL},
                               {NULL, NULL},
                               {"back again", "2"},
                               {NULL, NULL}};
    const int counts[6] = {2, 1, 1, 0, 2, 0};
    for (int n = 0; n < 6; n++) {
        /* the frame changes under the overlay's corner at first, later far from it; in
         * between only the overlay changes (nothing else would redraw its remnants) */
        vl_area a = n == 0 ? (vl_area){0, 0, 40, 20} : (vl_area){200, 150, 40, 20};
        if (n == 0 || n == 4) {
            for (uint32_t y = 0; y < a.height; y++)
                for (size_t b = 0; b < a.width * bpp; b++)
                    frame[((a.y + y) * 300 + a.x) * bpp + b] = (uint8_t)(n * 37 + y + b);
            CHECK(vl_display_flush(d, &a, frame + (a.y * 300 + a.x) * bpp, 300 * bpp) == 0,
                  "flush");
        }
        vl_display_set_overlay(d, texts[n], counts[n]);
        CHECK(vl_display_frame_done(d) == 0, "frame_done");
        expected_screen(d, frame, texts[n], counts[n], want);
        long wrong = 0;
        for (size_t i = 0; i < (size_t)700 * 500 * bpp; i++)
            wrong += g_mem.buf[g_mem.shown][i] != want[i];
        CHECK(wrong == 0,
              "overlay frame %d, %d buffers, bpp %zu: %ld bytes differ from the "
              "frame with its overlay",
              n, buffers, bpp, wrong);
    }
    free(frame);
    free(want);
    vl_display_close(d);
}

static void test_snapshot(void)
{
    vl_display *d;
    char err[256] = "";
    if (open_mem(&d, 32, 32, VL_RGB888, 2, 7, 5, VL_FIT_INTEGER, err, sizeof err)) {
        CHECK(0, "open: %s", err);
        return;
    }
    uint8_t px[7 * 5 * 3];
    for (size_t i = 0; i < sizeof px; i++)
        px[i] = (uint8_t)(i * 7 + 1);
    vl_area all = {0, 0, 7, 5};
    CHECK(vl_display_flush(d, &all, px, 7 * 3) == 0, "flush");
    const char *dir = getenv("VL_TEST_TMP") ? getenv("VL_TEST_TMP") : "/tmp";
    char path[512];
    snprintf(path, sizeof path, "%s/display-snapshot-%d.ppm", dir, (int)getpid());
    CHECK(vl_display_snapshot(d, path) == 0, "snapshot: %s", vl_display_error(d));
    vl_image img = {0};
    vl_err e = {{0}};
    CHECK(vl_image_load(path, &img, &e) == 0, "load: %s", e.msg);
    CHECK(img.width == 7 && img.height == 5 && img.channels == 3, "the frame's size: %ux%u",
          img.width, img.height);
    long wrong = 0;
    for (size_t i = 0; img.pixels && i < sizeof px; i++)
        wrong += (long)(img.pixels[i] * 255.0f + 0.5f) != px[i]; /* 8-bit values exactly */
    CHECK(wrong == 0, "%ld snapshot values differ from the frame", wrong);
    vl_image_free(&img);
    remove(path);
    CHECK(vl_display_snapshot(d, "/nonexistent-dir/x.ppm") != 0, "an unwritable path fails");
    vl_display_close(d);
}

static void test_parse(void)
{
    char err[128];
    vl_display_fit fit;
    uint32_t w = 1, h = 1;
    CHECK(vl_display_parse_fit("letterbox", &fit, err, sizeof err) == 0 && fit == VL_FIT_LETTERBOX,
          "letterbox");
    CHECK(vl_display_parse_fit("centre", &fit, err, sizeof err) == 0 && fit == VL_FIT_CENTRE,
          "centre");
    CHECK(vl_display_parse_fit("stretch", &fit, err, sizeof err) == VL_ERR_ARG &&
              strstr(err, "stretch"),
          "an unknown fit is named: %s", err);
    CHECK(vl_display_parse_mode("auto", &w, &h, err, sizeof err) == 0 && !w && !h, "auto");
    CHECK(vl_display_parse_mode("800x480", &w, &h, err, sizeof err) == 0 && w == 800 && h == 480,
          "800x480");
    const char *bad[] = {"800x",     "x480",      "800X480",   "0x480", "800x480p",
                         "-800x480", "70000x480", "800 x 480", ""};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        CHECK(vl_display_parse_mode(bad[i], &w, &h, err, sizeof err) == VL_ERR_ARG,
              "mode '%s' is refused", bad[i]);
}

static void test_specs(void)
{
    vl_display *d = NULL;
    char err[256] = "";
    CHECK(vl_display_open(&d, "vga:0", 64, 64, VL_RGB565, err, sizeof err) == VL_ERR_ARG &&
              strstr(err, "vga:0"),
          "an unknown display is named: %s", err);
    CHECK(vl_display_open(&d, "drm:/nonexistent/card9", 64, 64, VL_RGB565, err, sizeof err) < 0 &&
              strstr(err, "/nonexistent/card9"),
          "a missing card is named: %s", err);
    CHECK(vl_display_open(&d, "fbdev:/nonexistent/fb9", 64, 64, VL_RGB565, err, sizeof err) ==
                  VL_ERR_NO_DEVICE &&
              strstr(err, "/nonexistent/fb9"),
          "a missing fbdev: %s", err);
    vl_display_options o;
    vl_display_options_default(&o);
    CHECK(vl_display_open_with(&d, "file:/tmp/x.png", &o, err, sizeof err) == VL_ERR_ARG,
          "a file display needs a frame size: %s", err);
    CHECK(!d, "nothing opened");
}

int main(void)
{
    test_rules();
    test_too_large();
    test_follow();
    test_frames();
    test_overlay(1, VL_RGB565);
    test_overlay(2, VL_RGB565);
    test_overlay(2, VL_XRGB8888);
    test_snapshot();
    test_parse();
    test_specs();
    return vl_test_finish("test_display_place");
}
