/* The board file parser: [board], [display], [render], [kiosk], [source]; [knobs] is
 * handed to the knob configuration's own parser. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "board.h"
#include "vl_error.h"

typedef enum {
    SEC_NONE,
    SEC_BOARD,
    SEC_DISPLAY,
    SEC_RENDER,
    SEC_KIOSK,
    SEC_SOURCE,
    SEC_KNOBS
} section;

typedef struct {
    char *err;
    size_t err_len;
    const char *name;
    int line;
} ctx;

static int fail(ctx *cx, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int fail(ctx *cx, const char *fmt, ...)
{
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (cx->err && cx->err_len)
        snprintf(cx->err, cx->err_len, "%s:%d: %s", cx->name, cx->line, msg);
    return VL_ERR_FORMAT;
}

void vl_board_defaults(vl_board *b)
{
    memset(b, 0, sizeof *b);
    snprintf(b->connector, sizeof b->connector, "auto");
    b->fit = VL_FIT_INTEGER;
}

static int get_u32(ctx *cx, const char *key, const char *v, uint32_t lo, uint32_t hi, uint32_t *out)
{
    char *end;
    errno = 0;
    unsigned long n = strtoul(v, &end, 10);
    if (!*v || *end || errno || v[0] == '-' || n < lo || n > hi)
        return fail(cx, "%s: '%s' is not an integer in %u..%u", key, v, lo, hi);
    *out = (uint32_t)n;
    return VL_OK;
}

static int get_ms(ctx *cx, const char *key, const char *v, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double d = strtod(v, &end);
    if (!*v || *end || errno || !(d >= lo && d <= hi))
        return fail(cx, "%s: '%s' is not a number in %g..%g", key, v, lo, hi);
    *out = d;
    return VL_OK;
}

static int get_onoff(ctx *cx, const char *key, const char *v, int *out)
{
    if (!strcmp(v, "on") || !strcmp(v, "off")) {
        *out = !strcmp(v, "on");
        return VL_OK;
    }
    return fail(cx, "%s: expected on or off, got '%s'", key, v);
}

static int get_text(ctx *cx, const char *key, const char *v, char *out, size_t cap)
{
    if (strlen(v) >= cap)
        return fail(cx, "%s: longer than %zu characters", key, cap - 1);
    memcpy(out, v, strlen(v) + 1);
    return VL_OK;
}

static int unknown(ctx *cx, const char *sec, const char *key)
{
    return fail(cx, "unknown key '%s' in [%s]", key, sec);
}

static int set_board(ctx *cx, vl_board *b, const char *k, const char *v)
{
    if (!strcmp(k, "name"))
        return get_text(cx, k, v, b->name, sizeof b->name);
    if (!strcmp(k, "cpu"))
        return get_text(cx, k, v, b->cpu, sizeof b->cpu);
    if (!strcmp(k, "memory_mb"))
        return get_u32(cx, k, v, 1, 1u << 24, &b->memory_mb);
    return unknown(cx, "board", k);
}

static int display_spec_ok(const char *v)
{
    return !strcmp(v, "drm") || !strcmp(v, "sdl") || (!strncmp(v, "drm:", 4) && v[4]) ||
           (!strncmp(v, "fbdev:", 6) && v[6]) || (!strncmp(v, "file:", 5) && v[5]);
}

static int set_display(ctx *cx, vl_board *b, const char *k, const char *v)
{
    if (!strcmp(k, "device")) {
        if (!display_spec_ok(v))
            return fail(cx,
                        "device: '%s': expected drm, drm:/dev/dri/cardN, fbdev:/dev/fbN, "
                        "sdl or file:PATTERN",
                        v);
        return get_text(cx, k, v, b->display_device, sizeof b->display_device);
    }
    if (!strcmp(k, "connector"))
        return get_text(cx, k, v, b->connector, sizeof b->connector);
    if (!strcmp(k, "mode")) {
        if (!strcmp(v, "auto")) {
            b->mode_width = b->mode_height = 0;
            return VL_OK;
        }
        unsigned w, h;
        char tail;
        if (sscanf(v, "%ux%u%c", &w, &h, &tail) != 2 || !w || !h || w > 16384 || h > 16384 ||
            strchr(v, '-') || strchr(v, '+') || strchr(v, ' '))
            return fail(cx, "mode: '%s': expected WIDTHxHEIGHT (1..16384) or auto", v);
        b->mode_width = w;
        b->mode_height = h;
        return VL_OK;
    }
    if (!strcmp(k, "fit")) {
        static const char *const fits[] = {"integer", "letterbox", "centre"};
        for (int i = 0; i < 3; i++)
            if (!strcmp(v, fits[i])) {
                b->fit = (vl_board_fit)i;
                return VL_OK;
            }
        return fail(cx, "fit: expected integer, letterbox or centre, got '%s'", v);
    }
    if (!strcmp(k, "render_width"))
        return get_u32(cx, k, v, 0, 16384, &b->render_width);
    if (!strcmp(k, "render_height"))
        return get_u32(cx, k, v, 0, 16384, &b->render_height);
    return unknown(cx, "display", k);
}

static int set_render(ctx *cx, vl_board *b, const char *k, const char *v)
{
    if (!strcmp(k, "tile")) {
        b->has_tile = 1;
        return get_u32(cx, k, v, 1, 4096, &b->tile);
    }
    if (!strcmp(k, "threads")) {
        b->has_threads = 1;
        return get_u32(cx, k, v, 0, 256, &b->threads);
    }
    if (!strcmp(k, "format")) {
        static const vl_format fmts[] = {VL_GREY8, VL_RGB888, VL_RGB565, VL_XRGB8888};
        for (int i = 0; i < 4; i++)
            if (!strcmp(v, vl_format_name(fmts[i]))) {
                b->has_format = 1;
                b->format = fmts[i];
                return VL_OK;
            }
        return fail(cx, "format: expected grey8, rgb888, rgb565 or xrgb8888, got '%s'", v);
    }
    return unknown(cx, "render", k);
}

static int set_kiosk(ctx *cx, vl_board *b, const char *k, const char *v)
{
    if (!strcmp(k, "frame_budget_ms")) {
        b->has_frame_budget = 1;
        return get_ms(cx, k, v, 1, 60000, &b->frame_budget_ms);
    }
    if (!strcmp(k, "idle_ms")) {
        b->has_idle = 1;
        return get_ms(cx, k, v, 0, 600000, &b->idle_ms);
    }
    if (!strcmp(k, "overlay")) {
        b->has_overlay = 1;
        return get_onoff(cx, k, v, &b->overlay);
    }
    if (!strcmp(k, "overlay_seconds")) {
        b->has_overlay_seconds = 1;
        return get_ms(cx, k, v, 0, 3600, &b->overlay_seconds);
    }
    return unknown(cx, "kiosk", k);
}

static int set_source(ctx *cx, vl_board *b, const char *k, const char *v)
{
    if (!strcmp(k, "device")) {
        if (!((!strncmp(v, "v4l2:", 5) && v[5]) || (!strncmp(v, "file:", 5) && v[5])))
            return fail(cx, "device: '%s': expected v4l2:/dev/videoN or file:PATH[@RATE]", v);
        return get_text(cx, k, v, b->source_device, sizeof b->source_device);
    }
    if (!strcmp(k, "pixel_format")) {
        /* V4L2 fourcc codes: four bytes, the first in the lowest */
        static const char *const names[] = {"auto", "GREY", "Y10", "Y12", "Y16"};
        static const char *const codes[] = {"", "GREY", "Y10 ", "Y12 ", "Y16 "};
        for (int i = 0; i < 5; i++)
            if (!strcmp(v, names[i])) {
                const unsigned char *c = (const unsigned char *)codes[i];
                b->pixel_fourcc = i ? (uint32_t)c[0] | (uint32_t)c[1] << 8 | (uint32_t)c[2] << 16 |
                                          (uint32_t)c[3] << 24
                                    : 0;
                return VL_OK;
            }
        return fail(cx, "pixel_format: expected auto, GREY, Y10, Y12 or Y16, got '%s'", v);
    }
    if (!strcmp(k, "input"))
        return get_text(cx, k, v, b->input, sizeof b->input);
    if (!strcmp(k, "marker"))
        return get_onoff(cx, k, v, &b->marker);
    return unknown(cx, "source", k);
}

static int parse_line(ctx *cx, vl_board *b, char *s, section *sec)
{
    char *hash = strchr(s, '#');
    if (hash)
        *hash = 0;
    while (*s == ' ' || *s == '\t' || *s == '\r')
        s++;
    char *e = s + strlen(s);
    while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r'))
        *--e = 0;
    if (!*s)
        return VL_OK;
    if (*s == '[') {
        static const char *const names[] = {"[board]", "[display]", "[render]",
                                            "[kiosk]", "[source]",  "[knobs]"};
        for (int i = 0; i < 6; i++)
            if (!strcmp(s, names[i])) {
                *sec = (section)(i + 1);
                return VL_OK;
            }
        return fail(cx, "unknown section '%s'", s);
    }
    if (*sec == SEC_KNOBS)
        return VL_OK; /* the knob configuration's parser reads these */
    char *eq = strchr(s, '=');
    if (!eq)
        return fail(cx, "expected key = value");
    char *ke = eq;
    *eq = 0;
    while (ke > s && (ke[-1] == ' ' || ke[-1] == '\t'))
        *--ke = 0;
    char *v = eq + 1;
    while (*v == ' ' || *v == '\t')
        v++;
    if (!*s)
        return fail(cx, "empty key");
    switch (*sec) {
    case SEC_BOARD:
        return set_board(cx, b, s, v);
    case SEC_DISPLAY:
        return set_display(cx, b, s, v);
    case SEC_RENDER:
        return set_render(cx, b, s, v);
    case SEC_KIOSK:
        return set_kiosk(cx, b, s, v);
    case SEC_SOURCE:
        return set_source(cx, b, s, v);
    default:
        return fail(cx, "key '%s' before any section", s);
    }
}

int vl_board_parse(vl_board *b, vl_knob_config *knobs, const char *text, size_t len,
                   const char *name, char *err, size_t err_len)
{
    ctx cx = {err, err_len, name, 0};
    section sec = SEC_NONE;
    char line[4096];
    if (err && err_len)
        err[0] = 0;
    for (size_t i = 0; i < len;) {
        size_t j = i;
        while (j < len && text[j] != '\n')
            j++;
        cx.line++;
        if (j - i >= sizeof line)
            return fail(&cx, "line too long");
        memcpy(line, text + i, j - i);
        line[j - i] = 0;
        if (memchr(line, 0, j - i))
            return fail(&cx, "NUL byte");
        int rc = parse_line(&cx, b, line, &sec);
        if (rc)
            return rc;
        i = j + 1;
    }
    /* A board file without a [knobs] section maps no knobs; the knob parser treats text
     * before the first header as [knobs], which here is an error already reported. */
    return vl_knob_config_parse(knobs, text, len, name, err, err_len);
}
