/* The display's options: their defaults and the board file's values for them. */
#include <stdio.h>
#include <string.h>
#include "display.h"
#include "vl_error.h"

/* s for a one-line message: at most 40 bytes, those outside printable ASCII as '?'. */
static const char *printable(const char *s, char *buf, size_t len)
{
    size_t i = 0;
    for (; s[i] && i + 1 < len && i < 40; i++)
        buf[i] = s[i] >= 0x20 && s[i] < 0x7f ? s[i] : '?';
    buf[i] = '\0';
    return buf;
}

void vl_display_options_default(vl_display_options *o)
{
    memset(o, 0, sizeof *o);
    o->scene_format = VL_RGB565;
    o->fit = VL_FIT_INTEGER;
}

int vl_display_parse_fit(const char *s, vl_display_fit *out, char *err, size_t err_len)
{
    if (!strcmp(s, "integer"))
        *out = VL_FIT_INTEGER;
    else if (!strcmp(s, "letterbox"))
        *out = VL_FIT_LETTERBOX;
    else if (!strcmp(s, "centre") || !strcmp(s, "center"))
        *out = VL_FIT_CENTRE;
    else {
        char b[48];
        snprintf(err, err_len, "fit '%s': expected integer, letterbox or centre",
                 printable(s, b, sizeof b));
        return VL_ERR_ARG;
    }
    return 0;
}

/* A positive decimal below 65536 (no sign, no spaces); its end in *end. -1 if none. */
static long parse_side(const char *s, const char **end)
{
    long v = 0;
    const char *p = s;
    while (*p >= '0' && *p <= '9' && v < 65536)
        v = v * 10 + (*p++ - '0');
    *end = p;
    return p == s || v <= 0 || v >= 65536 ? -1 : v;
}

int vl_display_parse_mode(const char *s, uint32_t *width, uint32_t *height, char *err,
                          size_t err_len)
{
    if (!strcmp(s, "auto")) {
        *width = *height = 0;
        return 0;
    }
    const char *p;
    long w = parse_side(s, &p), h = -1;
    if (w > 0 && *p == 'x')
        h = parse_side(p + 1, &p);
    if (w <= 0 || h <= 0 || *p) {
        char b[48];
        snprintf(err, err_len, "mode '%s': expected auto or WIDTHxHEIGHT (1..65535 each)",
                 printable(s, b, sizeof b));
        return VL_ERR_ARG;
    }
    *width = (uint32_t)w;
    *height = (uint32_t)h;
    return 0;
}
