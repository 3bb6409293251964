/* The overlay in each pixel format: the box it returns, glyph pixels where the font has
 * them (scaled on a large frame), the box's dark colour elsewhere inside it, every byte
 * outside the box untouched (stride padding included), non-printable bytes drawn as '?',
 * cutting at small frames, and a font with 94 distinct, well-formed glyphs. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "overlay.h"
#include "overlay_font.h"
#include "../stream/stream_test.h"

#define PAD_BYTES 7 /* stride padding after each row: must stay untouched */

typedef struct {
    vl_format format;
    const char *name;
    uint8_t dark[4], light[4]; /* the colours as the renderer's bytes, written out here */
} format_case;

static format_case cases[4];

static void make_cases(void)
{
    /* RGB565 grey 16: r5 = 2, g6 = 4, b5 = 2 -> 0x1082; white 0xffff (host byte order) */
    uint16_t d565 = 0x1082, l565 = 0xffff;
    uint32_t dx = 0x00101010, lx = 0x00ffffff;
    cases[0] = (format_case){VL_GREY8, "grey8", {16}, {255}};
    cases[1] = (format_case){VL_RGB888, "rgb888", {16, 16, 16}, {255, 255, 255}};
    cases[2] = (format_case){VL_RGB565, "rgb565", {0}, {0}};
    memcpy(cases[2].dark, &d565, 2);
    memcpy(cases[2].light, &l565, 2);
    cases[3] = (format_case){VL_XRGB8888, "xrgb8888", {0}, {0}};
    memcpy(cases[3].dark, &dx, 4);
    memcpy(cases[3].light, &lx, 4);
}

typedef struct {
    uint8_t *px;
    uint32_t w, h;
    size_t stride, bpp, bytes;
} frame;

static uint8_t pattern(size_t i)
{
    return (uint8_t)(i * 31 + 7);
}

static frame make_frame(uint32_t w, uint32_t h, vl_format f)
{
    frame fr = {NULL, w, h, 0, vl_format_bytes_per_pixel(f), 0};
    fr.stride = (size_t)w * fr.bpp + PAD_BYTES;
    fr.bytes = fr.stride * h;
    fr.px = malloc(fr.bytes);
    for (size_t i = 0; i < fr.bytes; i++)
        fr.px[i] = pattern(i);
    return fr;
}

static const uint8_t *pixel(const frame *fr, uint32_t x, uint32_t y)
{
    return fr->px + (size_t)y * fr->stride + (size_t)x * fr->bpp;
}

/* Bytes outside the box (pixels and stride padding) that changed. */
static long changed_outside(const frame *fr, vl_area box)
{
    long n = 0;
    for (size_t i = 0; i < fr->bytes; i++) {
        size_t y = i / fr->stride, xb = i % fr->stride;
        int inside = y < box.height && xb < (size_t)box.width * fr->bpp;
        if (!inside && fr->px[i] != pattern(i))
            n++;
    }
    return n;
}

/* Whether the frame pixel shows the light (1), the dark (0) colour, or neither (-1). */
static int shade(const frame *fr, const format_case *c, uint32_t x, uint32_t y)
{
    const uint8_t *p = pixel(fr, x, y);
    if (!memcmp(p, c->light, fr->bpp))
        return 1;
    if (!memcmp(p, c->dark, fr->bpp))
        return 0;
    return -1;
}

static int font_lit(char ch, int gx, int gy)
{
    return vl_font5x7[ch - VL_FONT_FIRST][gy][gx] == '#';
}

/* Every font pixel of cell (line, col) showing ch, checked block by block at scale s. */
static long wrong_glyph(const frame *fr, const format_case *c, uint32_t s, int line, int col,
                        char ch)
{
    long wrong = 0;
    uint32_t x0 = (VL_OVERLAY_MARGIN + (uint32_t)col * VL_OVERLAY_CELL_WIDTH) * s;
    uint32_t y0 = (VL_OVERLAY_MARGIN + (uint32_t)line * VL_OVERLAY_CELL_HEIGHT) * s;
    for (int gy = 0; gy < VL_FONT_HEIGHT; gy++)
        for (int gx = 0; gx < VL_FONT_WIDTH; gx++)
            for (uint32_t dy = 0; dy < s; dy++)
                for (uint32_t dx = 0; dx < s; dx++)
                    wrong += shade(fr, c, x0 + (uint32_t)gx * s + dx, y0 + (uint32_t)gy * s + dy) !=
                             font_lit(ch, gx, gy);
    return wrong;
}

static void test_format(const format_case *c, uint32_t w, uint32_t h, uint32_t s)
{
    frame fr = make_frame(w, h, c->format);
    const char *lines[3] = {"Hi 42", "\x01x\x7f", NULL};
    vl_area box = vl_overlay_draw(fr.px, w, h, fr.stride, c->format, lines, 3);
    /* 5 cells of 6 less the last spacing column, 3 lines of 9 less the last two rows,
     * a margin of 2 all round, all times the scale */
    uint32_t bw = (5 * 6 - 1 + 4) * s, bh = (3 * 9 - 2 + 4) * s;
    CHECK(box.x == 0 && box.y == 0 && box.width == bw && box.height == bh,
          "%s %ux%u: box %ux%u at (%u,%u), expected %ux%u", c->name, w, h, box.width, box.height,
          box.x, box.y, bw, bh);
    CHECK(vl_overlay_scale(w, h) == s, "%s %ux%u: scale %u, expected %u", c->name, w, h,
          vl_overlay_scale(w, h), s);
    CHECK(changed_outside(&fr, box) == 0, "%s %ux%u: %ld bytes outside the box changed", c->name, w,
          h, changed_outside(&fr, box));
    long other = 0, lit = 0;
    for (uint32_t y = 0; y < box.height; y++)
        for (uint32_t x = 0; x < box.width; x++) {
            int sh = shade(&fr, c, x, y);
            other += sh < 0;
            lit += sh == 1;
        }
    CHECK(other == 0, "%s: %ld box pixels are neither the box nor the text colour", c->name, other);
    const char *want = "Hi 42";
    for (int col = 0; col < 5; col++)
        CHECK(wrong_glyph(&fr, c, s, 0, col, want[col]) == 0, "%s: '%c' drawn wrong", c->name,
              want[col]);
    /* bytes 0x01 and 0x7f are no printable ASCII: '?' */
    CHECK(wrong_glyph(&fr, c, s, 1, 0, '?') == 0, "%s: 0x01 is not drawn as '?'", c->name);
    CHECK(wrong_glyph(&fr, c, s, 1, 1, 'x') == 0, "%s: 'x' drawn wrong", c->name);
    CHECK(wrong_glyph(&fr, c, s, 1, 2, '?') == 0, "%s: 0x7f is not drawn as '?'", c->name);
    /* the lit pixels are exactly the glyphs': nothing lit between cells or lines */
    long font_px = 0;
    const char *all = "Hi42?x?";
    for (const char *p = all; *p; p++)
        for (int gy = 0; gy < VL_FONT_HEIGHT; gy++)
            for (int gx = 0; gx < VL_FONT_WIDTH; gx++)
                font_px += font_lit(*p, gx, gy);
    CHECK(lit == font_px * (long)s * (long)s, "%s: %ld lit pixels, the glyphs have %ld", c->name,
          lit, font_px * (long)s * (long)s);
    free(fr.px);
}

static void test_cut_and_empty(const format_case *c)
{
    frame fr = make_frame(20, 10, c->format);
    const char *lines[2] = {"a line longer than the frame", "and a second"};
    vl_area box = vl_overlay_draw(fr.px, 20, 10, fr.stride, c->format, lines, 2);
    CHECK(box.width == 20 && box.height == 10, "%s: the box is cut to the 20x10 frame: %ux%u",
          c->name, box.width, box.height);
    CHECK(changed_outside(&fr, box) == 0, "%s: the padding of a cut box is untouched", c->name);
    CHECK(wrong_glyph(&fr, c, 1, 0, 0, 'a') == 0, "%s: the first glyph is whole", c->name);
    free(fr.px);

    fr = make_frame(40, 30, c->format);
    vl_area none = vl_overlay_draw(fr.px, 40, 30, fr.stride, c->format, lines, 0);
    CHECK(!none.x && !none.y && !none.width && !none.height, "%s: no lines, no box", c->name);
    CHECK(changed_outside(&fr, none) == 0, "%s: no lines, nothing drawn", c->name);
    /* an empty line still makes a (margin-only) box one line tall */
    const char *empty[1] = {""};
    vl_area e = vl_overlay_draw(fr.px, 40, 30, fr.stride, c->format, empty, 1);
    CHECK(e.width == 4 && e.height == 11, "%s: an empty line: %ux%u", c->name, e.width, e.height);
    CHECK(changed_outside(&fr, e) == 0, "%s: an empty line's box only", c->name);
    free(fr.px);
}

static void test_font(void)
{
    long malformed = 0, same = 0, blank = 0;
    for (int g = 0; g < VL_FONT_GLYPHS; g++) {
        int on = 0;
        for (int y = 0; y < VL_FONT_HEIGHT; y++) {
            const char *row = vl_font5x7[g][y];
            malformed += strlen(row) != VL_FONT_WIDTH || strspn(row, "#.") != VL_FONT_WIDTH;
            on += (int)(strchr(row, '#') != NULL);
        }
        blank += g > 0 && !on;
        for (int h = 1; h < g; h++)
            same += !memcmp(vl_font5x7[g], vl_font5x7[h], sizeof vl_font5x7[g]);
    }
    CHECK(malformed == 0, "%ld glyph rows are not 5 of '#' and '.'", malformed);
    CHECK(blank == 0, "%ld printable glyphs other than space are blank", blank);
    CHECK(same == 0, "%ld pairs of glyphs are the same", same);
}

int main(void)
{
    make_cases();
    test_font();
    for (int i = 0; i < 4; i++) {
        test_format(&cases[i], 320, 240, 1);
        test_format(&cases[i], 800, 480, 2);
        test_format(&cases[i], 64, 48, 1);
        test_cut_and_empty(&cases[i]);
    }
    return vl_test_finish("test_overlay");
}
