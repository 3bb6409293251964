/* libFuzzer target: the overlay and the display's board-file values on any bytes. The
 * first bytes choose a frame size, pixel format and stride; the rest is cut at newlines
 * into lines of text (any bytes). The overlay must stay inside the frame and its box,
 * return a box within the frame, and the value parsers must accept only what they say. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "display.h"
#include "overlay.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define MAX_LINES 16
#define GUARD 64 /* bytes past the last row that must stay untouched */

static void check_parsers(const uint8_t *data, size_t size)
{
    char s[40], err[160];
    size_t n = size < sizeof s - 1 ? size : sizeof s - 1;
    memcpy(s, data, n);
    s[n] = '\0';
    uint32_t w = 7, h = 7;
    if (vl_display_parse_mode(s, &w, &h, err, sizeof err) == 0) {
        if (strcmp(s, "auto") && (!w || !h || w > 65535 || h > 65535 || !strchr(s, 'x')))
            abort();
    } else if (!memchr(err, '\0', sizeof err) || strchr(err, '\n')) {
        abort();
    }
    vl_display_fit fit;
    if (vl_display_parse_fit(s, &fit, err, sizeof err) == 0 && fit != VL_FIT_INTEGER &&
        fit != VL_FIT_LETTERBOX && fit != VL_FIT_CENTRE)
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    check_parsers(data, size);
    if (size < 4)
        return 0;
    static const vl_format formats[4] = {VL_GREY8, VL_RGB888, VL_RGB565, VL_XRGB8888};
    uint32_t width = data[0] % 200, height = data[1] % 120;
    vl_format f = formats[data[2] & 3];
    size_t bpp = vl_format_bytes_per_pixel(f), pad = data[3] % 8;
    size_t stride = width * bpp + pad, bytes = stride * height + GUARD;
    data += 4;
    size -= 4;
    /* the text: lines cut at '\n', NUL-terminated copies */
    char *text = malloc(size + 1);
    memcpy(text, data, size);
    text[size] = '\0';
    const char *lines[MAX_LINES];
    int n = 0;
    char *p = text;
    while (n < MAX_LINES && p <= text + size) {
        lines[n++] = p;
        char *nl = memchr(p, '\n', (size_t)(text + size - p));
        if (!nl)
            break;
        *nl = '\0';
        p = nl + 1;
    }
    uint8_t *px = malloc(bytes);
    memset(px, 0xa5, bytes);
    vl_area box = vl_overlay_draw(px, width, height, stride, f, lines, n);
    if (box.x || box.y || box.width > width || box.height > height)
        abort();
    if ((!width || !height) && (box.width || box.height))
        abort();
    for (size_t i = 0; i < bytes; i++) {
        size_t y = stride ? i / stride : SIZE_MAX, xb = stride ? i % stride : 0;
        int inside = y < box.height && xb < (size_t)box.width * bpp;
        if (!inside && px[i] != 0xa5)
            abort();
    }
    free(px);
    free(text);
    return 0;
}
