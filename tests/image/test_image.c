/* Tests of io/image.c: round trips, byte layout of the files, hand-made inputs, errors.
 * usage: test_image DIR CASE   (DIR receives the files the case writes) */
#include <math.h>
#include <png.h>
#include <zlib.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vl_error.h"
#include "vl_io.h"

static int failures;
static const char *dir;

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);               \
            failures++;                                                                            \
        }                                                                                          \
    } while (0)

/* Close enough for doubles computed two ways; the values checked are exact to ~1e-15. */
#define CHECK_NEAR(a, b, tol)                                                                      \
    do {                                                                                           \
        double a_ = (a), b_ = (b);                                                                 \
        if (!(fabs(a_ - b_) <= (tol))) {                                                           \
            fprintf(stderr, "%s:%d: %s = %.17g, expected %.17g\n", __FILE__, __LINE__, #a, a_,     \
                    b_);                                                                           \
            failures++;                                                                            \
        }                                                                                          \
    } while (0)

static const char *path_of(const char *name)
{
    static char buf[8][1024];
    static int next;
    char *p = buf[next++ % 8];
    snprintf(p, sizeof buf[0], "%s/%s", dir, name);
    return p;
}

static void write_bytes(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(data, 1, n, f) != n || fclose(f) != 0) {
        fprintf(stderr, "cannot write %s\n", path);
        exit(2);
    }
}

static uint8_t *read_bytes(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "cannot read %s\n", path);
        exit(2);
    }
    size_t cap = 1 << 20;
    uint8_t *p = malloc(cap);
    *n = fread(p, 1, cap, f);
    fclose(f);
    return p;
}

/* A header followed by raw bytes, as a test file. */
static void write_with_header(const char *path, const char *header, const void *data, size_t n)
{
    size_t h = strlen(header);
    uint8_t *buf = malloc(h + n + 1);
    memcpy(buf, header, h);
    if (n)
        memcpy(buf + h, data, n);
    write_bytes(path, buf, h + n);
    free(buf);
}

/* Expects loading `path` to fail with `code`, in one line naming the file and saying `what`. */
static void expect_load_error(const char *path, int code, const char *what)
{
    vl_image img;
    vl_err err = {{0}};
    int rc = vl_image_load(path, &img, &err);
    if (rc != code || !strstr(err.msg, path) || !strstr(err.msg, what) || strchr(err.msg, '\n')) {
        fprintf(stderr, "load %s: rc %d (want %d), message '%s' (want the path and '%s')\n", path,
                rc, code, err.msg, what);
        failures++;
    }
    CHECK(img.pixels == NULL && img.width == 0);
}

static void le32(uint8_t *p, float v)
{
    uint32_t b;
    memcpy(&b, &v, 4);
    p[0] = (uint8_t)b, p[1] = (uint8_t)(b >> 8), p[2] = (uint8_t)(b >> 16),
    p[3] = (uint8_t)(b >> 24);
}

static void be32(uint8_t *p, float v)
{
    uint32_t b;
    memcpy(&b, &v, 4);
    p[3] = (uint8_t)b, p[2] = (uint8_t)(b >> 8), p[1] = (uint8_t)(b >> 16),
    p[0] = (uint8_t)(b >> 24);
}

/* ---- PFM ---------------------------------------------------------------------------- */

static void pfm_roundtrip(uint32_t channels)
{
    enum { W = 3, H = 4 };
    float px[W * H * 3];
    for (int i = 0; i < W * H * 3; i++)
        px[i] = (float)i / 7.0f - 0.5f; /* outside 0..1 too: PFM keeps values as they are */
    vl_image img = {W, H, channels, px};
    const char *path = path_of(channels == 3 ? "rt3.pfm" : "rt1.pfm");
    vl_err err = {{0}};
    CHECK(vl_image_save_pfm(path, &img, &err) == 0);

    size_t n, row = (size_t)W * channels * 4;
    uint8_t *raw = read_bytes(path, &n);
    char header[64];
    int hl = snprintf(header, sizeof header, "%s\n%d %d\n-1.0\n", channels == 3 ? "PF" : "Pf", W,
                      H);
    CHECK(n == (size_t)hl + row * H);
    CHECK(memcmp(raw, header, (size_t)hl) == 0);
    /* The file's last row is the image's top row, little-endian. */
    uint8_t want[W * 3 * 4];
    for (size_t i = 0; i < (size_t)W * channels; i++)
        le32(want + 4 * i, px[i]);
    CHECK(memcmp(raw + n - row, want, row) == 0);
    for (size_t i = 0; i < (size_t)W * channels; i++)
        le32(want + 4 * i, px[(size_t)(H - 1) * W * channels + i]);
    CHECK(memcmp(raw + hl, want, row) == 0);
    free(raw);

    vl_image back;
    CHECK(vl_image_load(path, &back, &err) == 0);
    CHECK(back.width == W && back.height == H && back.channels == channels);
    CHECK(back.pixels && memcmp(back.pixels, px, (size_t)W * H * channels * 4) == 0);
    vl_image_free(&back);
    CHECK(back.pixels == NULL);
}

static void case_pfm(void)
{
    pfm_roundtrip(1);
    pfm_roundtrip(3);
}

static void case_pfm_big_endian(void)
{
    /* 2x2 grey, positive scale = big-endian, bottom row first: top row is 0.25 0.5. */
    const float file_order[4] = {0.75f, 1.0f, 0.25f, 0.5f};
    uint8_t data[16];
    for (int i = 0; i < 4; i++)
        be32(data + 4 * i, file_order[i]);
    const char *path = path_of("be.pfm");
    write_with_header(path, "Pf\n2 2\n1.0\n", data, sizeof data);
    vl_image img;
    vl_err err = {{0}};
    CHECK(vl_image_load(path, &img, &err) == 0);
    CHECK(img.width == 2 && img.height == 2 && img.channels == 1);
    if (img.pixels) {
        CHECK(img.pixels[0] == 0.25f && img.pixels[1] == 0.5f);
        CHECK(img.pixels[2] == 0.75f && img.pixels[3] == 1.0f);
    }
    vl_image_free(&img);

    /* RGB, 1x2, big-endian with a scale other than 1 (ignored) and CRLF-free spacing. */
    const float rgb[6] = {0.4f, 0.5f, 0.6f, 0.1f, 0.2f, 0.3f}; /* bottom pixel, then top */
    uint8_t d6[24];
    for (int i = 0; i < 6; i++)
        be32(d6 + 4 * i, rgb[i]);
    path = path_of("be3.pfm");
    write_with_header(path, "PF 1 2 4.5\n", d6, sizeof d6);
    CHECK(vl_image_load(path, &img, &err) == 0);
    CHECK(img.width == 1 && img.height == 2 && img.channels == 3);
    if (img.pixels) {
        CHECK(img.pixels[0] == 0.1f && img.pixels[1] == 0.2f && img.pixels[2] == 0.3f);
        CHECK(img.pixels[3] == 0.4f && img.pixels[4] == 0.5f && img.pixels[5] == 0.6f);
    }
    vl_image_free(&img);
}

/* ---- 8-bit round trips -------------------------------------------------------------- */

static void u8_roundtrip(const char *name, uint32_t channels, const char *magic)
{
    enum { W = 5, H = 3 };
    uint8_t px[W * H * 3];
    for (int i = 0; i < W * H * 3; i++)
        px[i] = (uint8_t)(i * 37 + 11);
    px[0] = 0, px[1] = 255;
    const char *path = path_of(name);
    vl_err err = {{0}};
    CHECK(vl_image_save_u8(path, px, W, H, channels, &err) == 0);
    size_t n;
    uint8_t *raw = read_bytes(path, &n);
    CHECK(n >= strlen(magic) && memcmp(raw, magic, strlen(magic)) == 0);
    if (magic[0] == 'P') { /* Netpbm: the raster is the bytes as given, top row first */
        size_t bytes = (size_t)W * H * channels;
        CHECK(n > bytes && memcmp(raw + n - bytes, px, bytes) == 0);
    }
    free(raw);

    vl_image img;
    CHECK(vl_image_load(path, &img, &err) == 0);
    CHECK(img.width == W && img.height == H && img.channels == channels);
    for (size_t i = 0; img.pixels && i < (size_t)W * H * channels; i++)
        if (img.pixels[i] != (float)(px[i] / 255.0)) {
            fprintf(stderr, "%s: sample %zu is %g, expected %d/255\n", name, i, img.pixels[i],
                    px[i]);
            failures++;
            break;
        }
    vl_image_free(&img);
}

static void case_u8(void)
{
    static const uint8_t png_magic[] = {0x89, 'P', 'N', 'G', 0};
    u8_roundtrip("grey.png", 1, (const char *)png_magic);
    u8_roundtrip("rgb.PNG", 3, (const char *)png_magic);
    u8_roundtrip("grey.pgm", 1, "P5\n5 3\n255\n");
    u8_roundtrip("rgb.ppm", 3, "P6\n5 3\n255\n");
    u8_roundtrip("rgb.any", 3, "P6\n");

    vl_err err = {{0}};
    uint8_t px[4] = {0};
    const char *path = path_of("no-such-dir/x.png");
    CHECK(vl_image_save_u8(path, px, 2, 2, 1, &err) == VL_ERR_IO && strstr(err.msg, path));
    CHECK(vl_image_save_u8(path_of("bad.pgm"), px, 2, 2, 2, &err) == VL_ERR_ARG);
    vl_image none = {2, 2, 1, NULL};
    CHECK(vl_image_save_pfm(path_of("bad.pfm"), &none, &err) == VL_ERR_ARG);
}

/* ---- 16-bit Netpbm ------------------------------------------------------------------ */

static void case_pnm16(void)
{
    /* 2x1 grey, maxval 65535, big-endian samples, a comment in the header. */
    const uint8_t g[4] = {0x01, 0x02, 0xff, 0xfe};
    const char *path = path_of("g16.pgm");
    write_with_header(path, "P5\n# 16-bit\n2 1\n65535\n", g, sizeof g);
    vl_image img;
    vl_err err = {{0}};
    CHECK(vl_image_load(path, &img, &err) == 0);
    CHECK(img.width == 2 && img.height == 1 && img.channels == 1);
    if (img.pixels) {
        CHECK(img.pixels[0] == (float)(258 / 65535.0));
        CHECK(img.pixels[1] == (float)(65534 / 65535.0));
    }
    vl_image_free(&img);

    /* 1x1 RGB, maxval 1000: still two bytes a sample, scaled by 1000. */
    const uint8_t c[6] = {0x00, 0x00, 0x01, 0xf4, 0x03, 0xe8};
    path = path_of("c16.ppm");
    write_with_header(path, "P6 1 1 1000\n", c, sizeof c);
    CHECK(vl_image_load(path, &img, &err) == 0);
    CHECK(img.channels == 3);
    if (img.pixels)
        CHECK(img.pixels[0] == 0.0f && img.pixels[1] == 0.5f && img.pixels[2] == 1.0f);
    vl_image_free(&img);

    /* Small maxval: one byte a sample. */
    const uint8_t s[2] = {1, 3};
    path = path_of("small.pgm");
    write_with_header(path, "P5 2 1 3\n", s, sizeof s);
    CHECK(vl_image_load(path, &img, &err) == 0);
    if (img.pixels)
        CHECK(img.pixels[0] == (float)(1 / 3.0) && img.pixels[1] == 1.0f);
    vl_image_free(&img);
}

/* ---- PNG variants written with libpng directly ---------------------------------------- */

static void write_png(const char *path, uint32_t w, uint32_t h, int type, int depth, int interlace,
                      const uint8_t *data, const png_color *palette, int n_palette,
                      const uint8_t *trns, int n_trns)
{
    FILE *f = fopen(path, "wb");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png_create_info_struct(png);
    if (!f || !png || !info || setjmp(png_jmpbuf(png))) {
        fprintf(stderr, "cannot write %s\n", path);
        exit(2);
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, w, h, depth, type, interlace, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    if (palette)
        png_set_PLTE(png, info, palette, n_palette);
    if (trns)
        png_set_tRNS(png, info, trns, n_trns, NULL);
    png_write_info(png, info);
    int channels = png_get_channels(png, info);
    size_t rowbytes = ((size_t)w * channels * depth + 7) / 8;
    png_bytep rows[64];
    for (uint32_t y = 0; y < h; y++)
        rows[y] = (png_bytep)data + y * rowbytes;
    png_write_image(png, rows);
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    fclose(f);
}

static vl_image load_ok(const char *path, uint32_t w, uint32_t h, uint32_t channels)
{
    vl_image img;
    vl_err err = {{0}};
    int rc = vl_image_load(path, &img, &err);
    if (rc || img.width != w || img.height != h || img.channels != channels) {
        fprintf(stderr, "load %s: rc %d '%s', %ux%u x%u (want %ux%u x%u)\n", path, rc, err.msg,
                img.width, img.height, img.channels, w, h, channels);
        failures++;
        vl_image_free(&img);
    }
    return img;
}

static void case_png(void)
{
    const uint8_t g16[4] = {0x01, 0x02, 0xff, 0xfe};
    write_png(path_of("g16.png"), 2, 1, PNG_COLOR_TYPE_GRAY, 16, 0, g16, NULL, 0, NULL, 0);
    vl_image img = load_ok(path_of("g16.png"), 2, 1, 1);
    if (img.pixels)
        CHECK(img.pixels[0] == (float)(258 / 65535.0) && img.pixels[1] == (float)(65534 / 65535.0));
    vl_image_free(&img);

    const uint8_t rgba16[8] = {0x12, 0x34, 0x56, 0x78, 0x9a, 0xbc, 0x00, 0x01};
    write_png(path_of("rgba16.png"), 1, 1, PNG_COLOR_TYPE_RGB_ALPHA, 16, 0, rgba16, NULL, 0, NULL,
              0);
    img = load_ok(path_of("rgba16.png"), 1, 1, 3); /* alpha dropped, not composited */
    if (img.pixels)
        CHECK(img.pixels[0] == (float)(0x1234 / 65535.0) &&
              img.pixels[1] == (float)(0x5678 / 65535.0) &&
              img.pixels[2] == (float)(0x9abc / 65535.0));
    vl_image_free(&img);

    const uint8_t ga[4] = {100, 7, 200, 9};
    write_png(path_of("ga.png"), 2, 1, PNG_COLOR_TYPE_GRAY_ALPHA, 8, 0, ga, NULL, 0, NULL, 0);
    img = load_ok(path_of("ga.png"), 2, 1, 1);
    if (img.pixels)
        CHECK(img.pixels[0] == (float)(100 / 255.0) && img.pixels[1] == (float)(200 / 255.0));
    vl_image_free(&img);

    const uint8_t bits[1] = {0xb0}; /* 1-bit grey: 1 0 1 1 0 0 0 0 */
    write_png(path_of("g1.png"), 8, 1, PNG_COLOR_TYPE_GRAY, 1, 0, bits, NULL, 0, NULL, 0);
    img = load_ok(path_of("g1.png"), 8, 1, 1);
    if (img.pixels)
        CHECK(img.pixels[0] == 1 && img.pixels[1] == 0 && img.pixels[2] == 1 &&
              img.pixels[3] == 1 && img.pixels[4] == 0 && img.pixels[7] == 0);
    vl_image_free(&img);

    /* 2-bit grey with a transparent grey level: scaled to 0..1, transparency ignored. */
    const uint8_t g2[1] = {0x1b}; /* 0 1 2 3 */
    const png_color_16 tgrey = {0, 0, 0, 0, 2};
    {
        FILE *f = fopen(path_of("g2.png"), "wb");
        png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
        png_infop info = png_create_info_struct(png);
        if (!f || !png || !info || setjmp(png_jmpbuf(png)))
            exit(2);
        png_init_io(png, f);
        png_set_IHDR(png, info, 4, 1, 2, PNG_COLOR_TYPE_GRAY, 0, 0, 0);
        png_set_tRNS(png, info, NULL, 0, &tgrey);
        png_write_info(png, info);
        png_write_row(png, g2);
        png_write_end(png, NULL);
        png_destroy_write_struct(&png, &info);
        fclose(f);
    }
    img = load_ok(path_of("g2.png"), 4, 1, 1);
    if (img.pixels)
        CHECK(img.pixels[0] == 0 && img.pixels[1] == (float)(85 / 255.0) &&
              img.pixels[2] == (float)(170 / 255.0) && img.pixels[3] == 1);
    vl_image_free(&img);

    /* Palette with a transparent entry: the colour stays, the transparency goes. */
    const png_color pal[2] = {{255, 0, 0}, {0, 0, 51}};
    const uint8_t trns[1] = {0};
    const uint8_t idx[2] = {0, 1};
    write_png(path_of("pal.png"), 2, 1, PNG_COLOR_TYPE_PALETTE, 8, 0, idx, pal, 2, trns, 1);
    img = load_ok(path_of("pal.png"), 2, 1, 3);
    if (img.pixels)
        CHECK(img.pixels[0] == 1 && img.pixels[1] == 0 && img.pixels[2] == 0 &&
              img.pixels[3] == 0 && img.pixels[4] == 0 && img.pixels[5] == 0.2f);
    vl_image_free(&img);

    /* Interlaced RGB: the passes must land where they belong. */
    uint8_t rgb[9 * 9 * 3];
    for (int i = 0; i < 9 * 9 * 3; i++)
        rgb[i] = (uint8_t)(i * 7);
    write_png(path_of("adam7.png"), 9, 9, PNG_COLOR_TYPE_RGB, 8, PNG_INTERLACE_ADAM7, rgb, NULL, 0,
              NULL, 0);
    img = load_ok(path_of("adam7.png"), 9, 9, 3);
    for (int i = 0; img.pixels && i < 9 * 9 * 3; i++)
        if (img.pixels[i] != (float)(rgb[i] / 255.0)) {
            CHECK(!"interlaced sample mismatch");
            break;
        }
    vl_image_free(&img);
}

/* ---- compare ------------------------------------------------------------------------ */

static void case_compare(void)
{
    vl_image_diff d;
    vl_err err = {{0}};
    float a_px[4] = {0.0f, 0.5f, 1.0f, 0.25f};
    float b_px[4] = {0.0f, 0.5f, 0.5f, 0.25f};
    vl_image a = {2, 2, 1, a_px}, b = {2, 2, 1, b_px};

    /* One of four samples off by 0.5: RMSE sqrt(0.25/4) = 0.25, PSNR 20 log10 4. */
    CHECK(vl_image_compare(&a, &b, &d, &err) == 0);
    CHECK_NEAR(d.rmse, 0.25, 1e-12);
    CHECK_NEAR(d.psnr_db, 12.041199826559248, 1e-9);
    CHECK_NEAR(d.max_abs, 0.5, 1e-12);
    CHECK_NEAR(d.share_over_1_255, 0.25, 0);

    CHECK(vl_image_compare(&a, &a, &d, &err) == 0);
    CHECK(d.rmse == 0 && d.max_abs == 0 && d.share_over_1_255 == 0);
    CHECK(isinf(d.psnr_db) && d.psnr_db > 0);

    /* One 8-bit step is not "different"; two are. Codes as the loaders make them. */
    /* 127 and 128 are the worst case: as floats they are 1/255 + 3e-8 apart. */
    float c_px[4] = {(float)(127 / 255.0), (float)(200 / 255.0), 0, 1};
    float e_px[4] = {(float)(128 / 255.0), (float)(202 / 255.0), 0, 1};
    vl_image c = {2, 2, 1, c_px}, e = {2, 2, 1, e_px};
    CHECK(vl_image_compare(&c, &e, &d, &err) == 0);
    CHECK_NEAR(d.share_over_1_255, 0.25, 0);
    CHECK_NEAR(d.max_abs * 255, 2.0, 1e-5);
    CHECK_NEAR(d.rmse, sqrt((1.0 + 4.0) / 4.0) / 255.0, 1e-8);
    /* ... but the slack is small: a few millionths past one step counts. */
    float f_px[4] = {0, 0, 0, 0}, h_px[4] = {(float)(1 / 255.0 + 3e-6), 0, 0, (float)(1 / 255.0)};
    vl_image f = {2, 2, 1, f_px}, hh = {2, 2, 1, h_px};
    CHECK(vl_image_compare(&f, &hh, &d, &err) == 0);
    CHECK_NEAR(d.share_over_1_255, 0.25, 0);

    /* Grey against RGB: grey replicated. Diffs 0, 0, 0.3 -> RMSE sqrt(0.09/3). */
    float g_px[1] = {0.5f}, rgb_px[3] = {0.5f, 0.5f, 0.8f};
    vl_image g = {1, 1, 1, g_px}, rgb = {1, 1, 3, rgb_px};
    CHECK(vl_image_compare(&g, &rgb, &d, &err) == 0);
    CHECK_NEAR(d.rmse, sqrt(0.03), 1e-7);
    CHECK_NEAR(d.max_abs, 0.3, 1e-7);
    CHECK_NEAR(d.share_over_1_255, 1.0, 0);
    CHECK(vl_image_compare(&rgb, &g, &d, &err) == 0);
    CHECK_NEAR(d.rmse, sqrt(0.03), 1e-7);

    /* RGB vs RGB, 2 pixels: diffs (0.1,0,0) and (0,0,0): share 0.5, RMSE sqrt(0.01/6). */
    float p_px[6] = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f},
          q_px[6] = {0.2f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f};
    vl_image p = {2, 1, 3, p_px}, q = {2, 1, 3, q_px};
    CHECK(vl_image_compare(&p, &q, &d, &err) == 0);
    CHECK_NEAR(d.rmse, sqrt(0.01 / 6), 1e-8);
    CHECK_NEAR(d.share_over_1_255, 0.5, 0);

    vl_image wide = {4, 1, 1, a_px};
    CHECK(vl_image_compare(&a, &wide, &d, &err) == VL_ERR_ARG);
    CHECK(strstr(err.msg, "2x2") && strstr(err.msg, "4x1"));
    vl_image two = {2, 2, 2, a_px};
    CHECK(vl_image_compare(&a, &two, &d, &err) == VL_ERR_ARG);
}

/* ---- bad input ---------------------------------------------------------------------- */

static void case_bad(void)
{
    uint8_t zeros[64] = {0};
    const char *p;

    p = path_of("trunc.pfm");
    write_with_header(p, "PF\n4 4\n-1.0\n", zeros, sizeof zeros); /* needs 192 bytes */
    expect_load_error(p, VL_ERR_FORMAT, "truncated");
    p = path_of("trunc-header.pfm");
    write_with_header(p, "PF\n4 4", NULL, 0);
    expect_load_error(p, VL_ERR_FORMAT, "truncated");
    p = path_of("trunc.pgm");
    write_with_header(p, "P5\n16 16\n255\n", zeros, sizeof zeros);
    expect_load_error(p, VL_ERR_FORMAT, "truncated");
    p = path_of("trunc16.pgm");
    write_with_header(p, "P5\n8 8\n65535\n", zeros, sizeof zeros); /* 8-bit would fit */
    expect_load_error(p, VL_ERR_FORMAT, "truncated");

    p = path_of("magic.pfm");
    write_with_header(p, "P7\n4 4\n-1.0\n", zeros, sizeof zeros);
    expect_load_error(p, VL_ERR_FORMAT, "bad magic");
    p = path_of("ascii.pgm");
    write_with_header(p, "P2\n1 1\n255\n0\n", NULL, 0);
    expect_load_error(p, VL_ERR_FORMAT, "bad magic");
    p = path_of("empty.pgm");
    write_with_header(p, "", NULL, 0);
    expect_load_error(p, VL_ERR_FORMAT, "empty");

    p = path_of("wide.pgm");
    write_with_header(p, "P5\n65537 1\n255\n", zeros, sizeof zeros);
    expect_load_error(p, VL_ERR_RANGE, "absurd");
    p = path_of("many.pfm");
    write_with_header(p, "Pf\n65536 4097\n-1\n", zeros, sizeof zeros); /* > 2^28 pixels */
    expect_load_error(p, VL_ERR_RANGE, "absurd");
    p = path_of("huge.ppm");
    write_with_header(p, "P6\n99999999999999999999 1\n255\n", zeros, sizeof zeros);
    expect_load_error(p, VL_ERR_RANGE, "absurd");

    p = path_of("zero.pgm");
    write_with_header(p, "P5\n0 4\n255\n", zeros, sizeof zeros);
    expect_load_error(p, VL_ERR_FORMAT, "bad header");
    p = path_of("maxval.pgm");
    write_with_header(p, "P5\n2 2\n65536\n", zeros, sizeof zeros);
    expect_load_error(p, VL_ERR_FORMAT, "maxval");
    p = path_of("letters.pgm");
    write_with_header(p, "P5\n2x 2\n255\n", zeros, sizeof zeros);
    expect_load_error(p, VL_ERR_FORMAT, "bad header");
    p = path_of("over.pgm");
    uint8_t over[4] = {0, 1, 2, 3};
    write_with_header(p, "P5\n2 2\n2\n", over, sizeof over);
    expect_load_error(p, VL_ERR_FORMAT, "exceeds maxval");
    p = path_of("scale.pfm");
    write_with_header(p, "Pf\n2 2\n0.0\n", zeros, sizeof zeros);
    expect_load_error(p, VL_ERR_FORMAT, "scale");
    p = path_of("nan.pfm");
    uint8_t nan[16] = {0, 0, 0xc0, 0x7f};
    write_with_header(p, "Pf\n2 2\n-1\n", nan, sizeof nan);
    expect_load_error(p, VL_ERR_FORMAT, "non-finite");

    /* A real PNG cut short, and one whose header claims far more pixels than it holds. */
    uint8_t px[32 * 32];
    for (size_t i = 0; i < sizeof px; i++)
        px[i] = (uint8_t)(i * 131 + (i >> 3));
    vl_err err = {{0}};
    CHECK(vl_image_save_u8(path_of("whole.png"), px, 32, 32, 1, &err) == 0);
    size_t n;
    uint8_t *raw = read_bytes(path_of("whole.png"), &n);
    p = path_of("cut.png");
    write_bytes(p, raw, n / 2);
    expect_load_error(p, VL_ERR_FORMAT, "truncated");
    p = path_of("sig.png");
    write_bytes(p, raw, 5);
    expect_load_error(p, VL_ERR_FORMAT, "truncated");
    /* Patch IHDR to 16000x16000 (within the limits, but 256 MB from 1 kB) and fix its CRC. */
    raw[16] = 0, raw[17] = 0, raw[18] = 0x3e, raw[19] = 0x80;
    raw[20] = 0, raw[21] = 0, raw[22] = 0x3e, raw[23] = 0x80;
    uint32_t crc = (uint32_t)crc32(0, raw + 12, 17);
    raw[29] = (uint8_t)(crc >> 24), raw[30] = (uint8_t)(crc >> 16), raw[31] = (uint8_t)(crc >> 8),
    raw[32] = (uint8_t)crc;
    p = path_of("liar.png");
    write_bytes(p, raw, n);
    expect_load_error(p, VL_ERR_FORMAT, "truncated");
    raw[17] = 0x01, raw[18] = 0x01, raw[19] = 0x00; /* 65792 wide */
    crc = (uint32_t)crc32(0, raw + 12, 17);
    raw[29] = (uint8_t)(crc >> 24), raw[30] = (uint8_t)(crc >> 16), raw[31] = (uint8_t)(crc >> 8),
    raw[32] = (uint8_t)crc;
    p = path_of("wide.png");
    write_bytes(p, raw, n);
    expect_load_error(p, VL_ERR_RANGE, "absurd");
    free(raw);

    p = path_of("missing.pfm");
    expect_load_error(p, VL_ERR_IO, "No such file");

    /* The memory entry point labels messages with the name it is given. */
    vl_image img;
    CHECK(vl_image_decode("P5 1 1 255\n", 11, "mem.pgm", &img, &err) == VL_ERR_FORMAT);
    CHECK(strstr(err.msg, "mem.pgm: truncated") == err.msg);
}

/* Files the CLI tests compare: the 2x2 pair of case_compare, and a 3x2 image. */
static void case_fixtures(void)
{
    const uint8_t a[4] = {0, 128, 255, 64}, b[4] = {0, 128, 127, 64}, c[6] = {0};
    vl_err err = {{0}};
    CHECK(vl_image_save_u8(path_of("cli-a.pgm"), a, 2, 2, 1, &err) == 0);
    CHECK(vl_image_save_u8(path_of("cli-b.png"), b, 2, 2, 1, &err) == 0);
    CHECK(vl_image_save_u8(path_of("cli-c.pgm"), c, 3, 2, 1, &err) == 0);
}

int main(int argc, char **argv)
{
    static const struct {
        const char *name;
        void (*fn)(void);
    } cases[] = {
        {"pfm", case_pfm}, {"pfm_big_endian", case_pfm_big_endian},
        {"u8", case_u8},   {"pnm16", case_pnm16},
        {"png", case_png}, {"compare", case_compare},
        {"bad", case_bad}, {"fixtures", case_fixtures},
    };
    if (argc != 3) {
        fprintf(stderr, "usage: test_image DIR CASE\n");
        return 2;
    }
    dir = argv[1];
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        if (!strcmp(argv[2], cases[i].name)) {
            cases[i].fn();
            if (failures)
                fprintf(stderr, "%s: %d check(s) failed\n", argv[2], failures);
            return failures ? 1 : 0;
        }
    fprintf(stderr, "test_image: unknown case '%s'\n", argv[2]);
    return 2;
}
