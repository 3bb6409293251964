/* Conversion of accumulated brightness to display formats, with optional ordered dithering. */
#include <string.h>
#include "render.h"
#include "render_internal.h"
#include "vl_fixed.h"

/* 4x4 Bayer matrix: thresholds (m + 1/2) / 16 of one output level. */
static const uint8_t bayer4[4][4] = {{0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};

/* Without dithering every level rounds to nearest: the threshold is half a level. */
#define VL_QUANT_ROUND_Q30 ((uint64_t)1 << 29)

size_t vl_format_bytes_per_pixel(vl_format f)
{
    switch (f) {
    case VL_GREY8:
        return 1;
    case VL_RGB888:
        return 3;
    case VL_RGB565:
        return 2;
    case VL_XRGB8888:
        return 4;
    }
    return 0;
}

/* Level 0..max of a Q30 brightness, clamped to [0, 1]. */
static inline uint32_t quantise(uint32_t v_q30, uint32_t max, uint64_t threshold_q30)
{
    if (v_q30 > VL_ONE_Q30)
        v_q30 = VL_ONE_Q30;
    uint32_t level = (uint32_t)(((uint64_t)v_q30 * max + threshold_q30) >> 30);
    return level > max ? max : level;
}

static void put_pixel(const vl_accum *p, vl_format f, uint64_t th, uint8_t *out)
{
    const uint32_t *c = p->c_q30;
    switch (f) {
    case VL_GREY8: {
        /* Rec. 601 luma with weights summing to 256, exact for grey */
        uint32_t r = c[0] > VL_ONE_Q30 ? VL_ONE_Q30 : c[0];
        uint32_t g = c[1] > VL_ONE_Q30 ? VL_ONE_Q30 : c[1];
        uint32_t b = c[2] > VL_ONE_Q30 ? VL_ONE_Q30 : c[2];
        uint32_t y = (uint32_t)(((uint64_t)r * 77 + (uint64_t)g * 150 + (uint64_t)b * 29 + 128) >>
                                8);
        out[0] = (uint8_t)quantise(y, 255, th);
        break;
    }
    case VL_RGB888:
        for (int i = 0; i < 3; i++)
            out[i] = (uint8_t)quantise(c[i], 255, th);
        break;
    case VL_RGB565: {
        uint16_t v = (uint16_t)(quantise(c[0], 31, th) << 11 | quantise(c[1], 63, th) << 5 |
                                quantise(c[2], 31, th));
        memcpy(out, &v, 2);
        break;
    }
    case VL_XRGB8888: {
        uint32_t v = quantise(c[0], 255, th) << 16 | quantise(c[1], 255, th) << 8 |
                     quantise(c[2], 255, th);
        memcpy(out, &v, 4);
        break;
    }
    }
}

static void convert_area(const vl_renderer *r, vl_area a, vl_format f, int dither, void *out,
                         size_t stride)
{
    size_t bpp = vl_format_bytes_per_pixel(f);
    for (uint32_t y = 0; y < a.height; y++) {
        uint8_t *row = (uint8_t *)out + y * stride;
        for (uint32_t x = 0; x < a.width; x++) {
            uint32_t ix = a.x + x, iy = a.y + y;
            uint64_t th = dither ? ((uint64_t)(2 * bayer4[iy & 3][ix & 3] + 1) << 25)
                                 : VL_QUANT_ROUND_Q30;
            put_pixel(vl_renderer_pixel(r, ix, iy), f, th, row + x * bpp);
        }
    }
}

void vl_renderer_tile_pixels(const vl_renderer *r, uint32_t tile, vl_format format, void *out,
                             size_t stride)
{
    convert_area(r, vl_renderer_tile_area(r, tile), format, vl_renderer_dither(r), out, stride);
}

void vl_renderer_read_pixels(const vl_renderer *r, vl_format format, void *out, size_t stride)
{
    uint32_t n = vl_renderer_tile_count(r);
    size_t bpp = vl_format_bytes_per_pixel(format);
    for (uint32_t t = 0; t < n; t++) {
        vl_area a = vl_renderer_tile_area(r, t);
        convert_area(r, a, format, vl_renderer_dither(r), (uint8_t *)out + a.y * stride + a.x * bpp,
                     stride);
    }
}

void vl_pixels_to_u8(const void *pixels, vl_format f, size_t n, uint8_t *out)
{
    const uint8_t *px = pixels;
    for (size_t i = 0; i < n; i++) {
        switch (f) {
        case VL_GREY8:
            out[i] = px[i];
            break;
        case VL_RGB888:
            memcpy(out + 3 * i, px + 3 * i, 3);
            break;
        case VL_RGB565: {
            /* each level to the nearest 8-bit value: 31 -> 255, 63 -> 255 */
            uint16_t v;
            memcpy(&v, px + 2 * i, 2);
            uint32_t r5 = v >> 11, g6 = (v >> 5) & 63, b5 = v & 31;
            out[3 * i] = (uint8_t)((r5 * 255 + 15) / 31);
            out[3 * i + 1] = (uint8_t)((g6 * 255 + 31) / 63);
            out[3 * i + 2] = (uint8_t)((b5 * 255 + 15) / 31);
            break;
        }
        case VL_XRGB8888: {
            uint32_t v;
            memcpy(&v, px + 4 * i, 4);
            out[3 * i] = (uint8_t)(v >> 16);
            out[3 * i + 1] = (uint8_t)(v >> 8);
            out[3 * i + 2] = (uint8_t)v;
            break;
        }
        }
    }
}
