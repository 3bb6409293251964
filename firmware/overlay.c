/* The overlay: text in a dark box at the top left of a frame, in any pixel format. The box
 * is sized from the longest line and cut at the frame's edges; a NULL line is empty. */
#include <string.h>
#include "overlay.h"
#include "overlay_font.h"

uint32_t vl_overlay_scale(uint32_t width, uint32_t height)
{
    uint32_t s = width / 320 < height / 240 ? width / 320 : height / 240;
    return s ? s : 1;
}

/* A pixel of grey level v in format f, bytes as the renderer writes them. */
static void grey_pixel(vl_format f, uint8_t v, uint8_t *out)
{
    switch (f) {
    case VL_GREY8:
        out[0] = v;
        break;
    case VL_RGB888:
        out[0] = out[1] = out[2] = v;
        break;
    case VL_RGB565: {
        uint16_t p = (uint16_t)((v >> 3) << 11 | (v >> 2) << 5 | (v >> 3));
        memcpy(out, &p, 2);
        break;
    }
    case VL_XRGB8888: {
        uint32_t p = (uint32_t)v << 16 | (uint32_t)v << 8 | v;
        memcpy(out, &p, 4);
        break;
    }
    }
}

/* Whether font pixel (gx, gy) of byte c is lit; c outside printable ASCII is '?'. */
static int lit(unsigned char c, uint32_t gx, uint32_t gy)
{
    if (c < VL_FONT_FIRST || c >= VL_FONT_FIRST + VL_FONT_GLYPHS)
        c = '?';
    if (gx >= VL_FONT_WIDTH || gy >= VL_FONT_HEIGHT)
        return 0; /* the space between cells */
    return vl_font5x7[c - VL_FONT_FIRST][gy][gx] == '#';
}

/* The box's size before cutting at the frame, in frame pixels. */
static void box_size(const char *const *lines, int n, uint32_t s, uint64_t *w, uint64_t *h)
{
    size_t longest = 0;
    for (int i = 0; i < n; i++) {
        size_t len = lines[i] ? strlen(lines[i]) : 0;
        if (len > longest)
            longest = len;
    }
    /* the last cell's spacing column and the last line's spacing rows are margin enough */
    uint64_t text_w = longest ? (uint64_t)longest * VL_OVERLAY_CELL_WIDTH - 1 : 0;
    uint64_t text_h = (uint64_t)n * VL_OVERLAY_CELL_HEIGHT - 2;
    *w = (text_w + 2 * VL_OVERLAY_MARGIN) * s;
    *h = (text_h + 2 * VL_OVERLAY_MARGIN) * s;
}

vl_area vl_overlay_draw(void *pixels, uint32_t width, uint32_t height, size_t stride,
                        vl_format format, const char *const *lines, int n_lines)
{
    vl_area box = {0, 0, 0, 0};
    if (n_lines <= 0 || !width || !height)
        return box;
    uint32_t s = vl_overlay_scale(width, height);
    uint64_t w, h;
    box_size(lines, n_lines, s, &w, &h);
    box.width = w < width ? (uint32_t)w : width;
    box.height = h < height ? (uint32_t)h : height;
    size_t bpp = vl_format_bytes_per_pixel(format);
    uint8_t dark[4], light[4];
    grey_pixel(format, VL_OVERLAY_BOX_GREY, dark);
    grey_pixel(format, VL_OVERLAY_TEXT_GREY, light);
    const uint32_t margin = VL_OVERLAY_MARGIN * s;
    for (uint32_t y = 0; y < box.height; y++) {
        uint8_t *row = (uint8_t *)pixels + (size_t)y * stride;
        /* which line and font row this frame row shows, if any */
        uint32_t ty = y >= margin ? (y - margin) / s : UINT32_MAX;
        uint32_t line = ty / VL_OVERLAY_CELL_HEIGHT, gy = ty % VL_OVERLAY_CELL_HEIGHT;
        const char *text = ty != UINT32_MAX && line < (uint32_t)n_lines ? lines[line] : NULL;
        size_t len = text ? strlen(text) : 0;
        for (uint32_t x = 0; x < box.width; x++) {
            int on = 0;
            if (len && x >= margin) {
                uint32_t tx = (x - margin) / s;
                uint32_t cell = tx / VL_OVERLAY_CELL_WIDTH, gx = tx % VL_OVERLAY_CELL_WIDTH;
                on = cell < len && lit((unsigned char)text[cell], gx, gy);
            }
            memcpy(row + (size_t)x * bpp, on ? light : dark, bpp);
        }
    }
    return box;
}
