/* The board file parser: [board], [display], [render], [kiosk], [source] through one key
 * table; [knobs] goes to the knob configuration in the same pass of the INI lexer. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "board.h"
#include "vl_error.h"
#include "vl_ini.h"

typedef struct {
    vl_err *err;
    vl_ini_where w; /* its section and key name the value in every message */
} ctx;

static int fail(ctx *cx, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int fail(ctx *cx, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vl_ini_vfail(cx->err, VL_ERR_FORMAT, &cx->w, fmt, ap);
    va_end(ap);
    return VL_ERR_FORMAT;
}

void vl_board_defaults(vl_board *b)
{
    memset(b, 0, sizeof *b);
    snprintf(b->connector, sizeof b->connector, "auto");
    b->fit = VL_FIT_INTEGER;
}

static int get_u32(ctx *cx, const char *v, uint32_t lo, uint32_t hi, uint32_t *out)
{
    char *end;
    errno = 0;
    unsigned long n = strtoul(v, &end, 10);
    if (!*v || *end || errno || v[0] == '-' || n < lo || n > hi)
        return fail(cx, "'%s' is not an integer in %u..%u", v, lo, hi);
    *out = (uint32_t)n;
    return VL_OK;
}

static int get_ms(ctx *cx, const char *v, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double d = strtod(v, &end);
    if (!*v || *end || errno || !(d >= lo && d <= hi))
        return fail(cx, "'%s' is not a number in %g..%g", v, lo, hi);
    *out = d;
    return VL_OK;
}

static int get_onoff(ctx *cx, const char *v, int *out)
{
    if (!strcmp(v, "on") || !strcmp(v, "off")) {
        *out = !strcmp(v, "on");
        return VL_OK;
    }
    return fail(cx, "expected on or off, got '%s'", v);
}

static int get_text(ctx *cx, const char *v, char *out, size_t cap)
{
    if (strlen(v) >= cap)
        return fail(cx, "longer than %zu characters", cap - 1);
    memcpy(out, v, strlen(v) + 1);
    return VL_OK;
}

/* ---- [board] ---- */

static int set_board_name(ctx *cx, vl_board *b, const char *v)
{
    return get_text(cx, v, b->name, sizeof b->name);
}

static int set_board_cpu(ctx *cx, vl_board *b, const char *v)
{
    return get_text(cx, v, b->cpu, sizeof b->cpu);
}

static int set_board_memory(ctx *cx, vl_board *b, const char *v)
{
    return get_u32(cx, v, 1, 1u << 24, &b->memory_mb);
}

/* ---- [display] ---- */

static int display_spec_ok(const char *v)
{
    return !strcmp(v, "drm") || !strcmp(v, "sdl") || (!strncmp(v, "drm:", 4) && v[4]) ||
           (!strncmp(v, "fbdev:", 6) && v[6]) || (!strncmp(v, "file:", 5) && v[5]);
}

static int set_display_device(ctx *cx, vl_board *b, const char *v)
{
    if (!display_spec_ok(v))
        return fail(
            cx, "'%s': expected drm, drm:/dev/dri/cardN, fbdev:/dev/fbN, sdl or file:PATTERN", v);
    return get_text(cx, v, b->display_device, sizeof b->display_device);
}

static int set_display_connector(ctx *cx, vl_board *b, const char *v)
{
    return get_text(cx, v, b->connector, sizeof b->connector);
}

static int set_display_mode(ctx *cx, vl_board *b, const char *v)
{
    if (!strcmp(v, "auto")) {
        b->mode_width = b->mode_height = 0;
        return VL_OK;
    }
    unsigned w, h;
    char tail;
    if (sscanf(v, "%ux%u%c", &w, &h, &tail) != 2 || !w || !h || w > 16384 || h > 16384 ||
        strchr(v, '-') || strchr(v, '+') || strchr(v, ' '))
        return fail(cx, "'%s': expected WIDTHxHEIGHT (1..16384) or auto", v);
    b->mode_width = w;
    b->mode_height = h;
    return VL_OK;
}

static int set_display_fit(ctx *cx, vl_board *b, const char *v)
{
    static const char *const fits[] = {"integer", "letterbox", "centre"};
    for (int i = 0; i < 3; i++)
        if (!strcmp(v, fits[i])) {
            b->fit = (vl_board_fit)i;
            return VL_OK;
        }
    return fail(cx, "expected integer, letterbox or centre, got '%s'", v);
}

static int set_display_render_width(ctx *cx, vl_board *b, const char *v)
{
    return get_u32(cx, v, 0, 16384, &b->render_width);
}

static int set_display_render_height(ctx *cx, vl_board *b, const char *v)
{
    return get_u32(cx, v, 0, 16384, &b->render_height);
}

/* ---- [render] ---- */

static int set_render_tile(ctx *cx, vl_board *b, const char *v)
{
    b->has_tile = 1;
    return get_u32(cx, v, 1, 4096, &b->tile);
}

static int set_render_threads(ctx *cx, vl_board *b, const char *v)
{
    b->has_threads = 1;
    return get_u32(cx, v, 0, 256, &b->threads);
}

static int set_render_format(ctx *cx, vl_board *b, const char *v)
{
    static const vl_format fmts[] = {VL_GREY8, VL_RGB888, VL_RGB565, VL_XRGB8888};
    for (int i = 0; i < 4; i++)
        if (!strcmp(v, vl_format_name(fmts[i]))) {
            b->has_format = 1;
            b->format = fmts[i];
            return VL_OK;
        }
    return fail(cx, "expected grey8, rgb888, rgb565 or xrgb8888, got '%s'", v);
}

/* ---- [kiosk] ---- */

static int set_kiosk_budget(ctx *cx, vl_board *b, const char *v)
{
    b->has_frame_budget = 1;
    return get_ms(cx, v, 1, 60000, &b->frame_budget_ms);
}

static int set_kiosk_idle(ctx *cx, vl_board *b, const char *v)
{
    b->has_idle = 1;
    return get_ms(cx, v, 0, 600000, &b->idle_ms);
}

static int set_kiosk_overlay(ctx *cx, vl_board *b, const char *v)
{
    b->has_overlay = 1;
    return get_onoff(cx, v, &b->overlay);
}

static int set_kiosk_overlay_seconds(ctx *cx, vl_board *b, const char *v)
{
    b->has_overlay_seconds = 1;
    return get_ms(cx, v, 0, 3600, &b->overlay_seconds);
}

/* ---- [source] ---- */

static int set_source_device(ctx *cx, vl_board *b, const char *v)
{
    if (!((!strncmp(v, "v4l2:", 5) && v[5]) || (!strncmp(v, "file:", 5) && v[5])))
        return fail(cx, "'%s': expected v4l2:/dev/videoN or file:PATH[@RATE]", v);
    return get_text(cx, v, b->source_device, sizeof b->source_device);
}

static int set_source_pixel_format(ctx *cx, vl_board *b, const char *v)
{
    if (vl_board_fourcc_parse(v, &b->pixel_fourcc))
        return fail(cx, "expected auto, GREY, Y10, Y12 or Y16, got '%s'", v);
    return VL_OK;
}

static int set_source_input(ctx *cx, vl_board *b, const char *v)
{
    return get_text(cx, v, b->input, sizeof b->input);
}

static int set_source_marker(ctx *cx, vl_board *b, const char *v)
{
    return get_onoff(cx, v, &b->marker);
}

static int set_source_ctrl(ctx *cx, vl_board *b, const char *v)
{
    const char *eq = strchr(v, '=');
    if (!eq || eq == v || !eq[1])
        return fail(cx, "'%s': expected NAME=VALUE", v);
    if (b->n_ctrls >= VL_BOARD_MAX_CTRLS)
        return fail(cx, "at most %d controls", VL_BOARD_MAX_CTRLS);
    int rc = get_text(cx, v, b->ctrls[b->n_ctrls], sizeof b->ctrls[0]);
    if (rc == 0)
        b->n_ctrls++;
    return rc;
}

int vl_board_fourcc_parse(const char *v, uint32_t *fourcc)
{
    /* V4L2 fourcc codes: four bytes, the first in the lowest */
    static const char *const names[] = {"auto", "GREY", "Y10", "Y12", "Y16"};
    static const char *const codes[] = {"", "GREY", "Y10 ", "Y12 ", "Y16 "};
    for (int i = 0; i < 5; i++)
        if (!strcmp(v, names[i])) {
            const unsigned char *c = (const unsigned char *)codes[i];
            *fourcc = i ? (uint32_t)c[0] | (uint32_t)c[1] << 8 | (uint32_t)c[2] << 16 |
                              (uint32_t)c[3] << 24
                        : 0;
            return VL_OK;
        }
    return VL_ERR_FORMAT;
}

/* ---- the key table ---- */

typedef int (*key_setter)(ctx *cx, vl_board *b, const char *v);

static const struct key_def {
    const char *section, *name;
    key_setter set;
} keys[] = {
    {"board", "name", set_board_name},
    {"board", "cpu", set_board_cpu},
    {"board", "memory_mb", set_board_memory},
    {"display", "device", set_display_device},
    {"display", "connector", set_display_connector},
    {"display", "mode", set_display_mode},
    {"display", "fit", set_display_fit},
    {"display", "render_width", set_display_render_width},
    {"display", "render_height", set_display_render_height},
    {"render", "tile", set_render_tile},
    {"render", "threads", set_render_threads},
    {"render", "format", set_render_format},
    {"kiosk", "frame_budget_ms", set_kiosk_budget},
    {"kiosk", "idle_ms", set_kiosk_idle},
    {"kiosk", "overlay", set_kiosk_overlay},
    {"kiosk", "overlay_seconds", set_kiosk_overlay_seconds},
    {"source", "device", set_source_device},
    {"source", "pixel_format", set_source_pixel_format},
    {"source", "input", set_source_input},
    {"source", "marker", set_source_marker},
    {"source", "ctrl", set_source_ctrl},
};
#define N_KEYS ((int)(sizeof keys / sizeof keys[0]))

int vl_board_has_section(const char *section)
{
    for (int i = 0; i < N_KEYS; i++)
        if (!strcmp(keys[i].section, section))
            return 1;
    return 0;
}

/* The one path behind files and --set: w names the section and key. */
static int assign(vl_board *b, const vl_ini_where *w, const char *value, vl_err *err)
{
    ctx cx = {err, *w};
    for (int i = 0; i < N_KEYS; i++)
        if (!strcmp(keys[i].section, w->section) && !strcmp(keys[i].name, w->key))
            return keys[i].set(&cx, b, value);
    cx.w.key = NULL;
    return fail(&cx, "unknown key '%s'", w->key);
}

int vl_board_set(vl_board *b, const char *section, const char *key, const char *value, vl_err *err)
{
    vl_ini_where w = {"--set", 0, section, key};
    return assign(b, &w, value, err);
}

static int parse_item(vl_board *b, vl_knob_config *knobs, const vl_ini_lexer *lx,
                      const vl_ini_item *it, vl_err *err)
{
    vl_ini_where w = vl_ini_where_of(lx, it);
    ctx cx = {err, w};
    if (it->kind == VL_INI_SECTION) {
        if (strcmp(it->section, "knobs") && !vl_board_has_section(it->section)) {
            cx.w.section = NULL;
            return fail(&cx, "unknown section [%s]", it->section);
        }
        return VL_OK;
    }
    if (!it->section)
        return fail(&cx, "key '%s' before any section", it->key);
    if (!strcmp(it->section, "knobs"))
        return vl_knob_config_key(knobs, it, &w, err);
    w.key = it->key;
    return assign(b, &w, it->value, err);
}

int vl_board_parse(vl_board *b, vl_knob_config *knobs, const char *text, size_t len,
                   const char *name, char *err, size_t err_len)
{
    vl_ini_lexer *lx = malloc(sizeof *lx);
    vl_ini_item it;
    vl_err e = {{0}};
    int rc;

    if (err && err_len)
        err[0] = 0;
    if (!lx) {
        if (err && err_len)
            snprintf(err, err_len, "%s: out of memory", name);
        return VL_ERR_NOMEM;
    }
    vl_ini_init(lx, text, len, name);
    while ((rc = vl_ini_next(lx, &it, &e)) == 1) {
        rc = parse_item(b, knobs, lx, &it, &e);
        if (rc)
            break;
    }
    free(lx);
    /* A board file without a [knobs] section maps no knobs. */
    if (rc == 0)
        rc = vl_knob_config_check(knobs, name, &e);
    if (rc && err && err_len)
        snprintf(err, err_len, "%s", e.msg);
    return rc;
}

int vl_board_source_options(vl_board *b, const char *spec, char *device, size_t cap, vl_err *err)
{
    char buf[VL_PATH_MAX + 512];
    vl_ini_where w = {"--source", 0, NULL, NULL};
    if (strlen(spec) >= sizeof buf)
        return vl_ini_fail(err, VL_ERR_RANGE, &w, "longer than %zu bytes", sizeof buf - 1);
    memcpy(buf, spec, strlen(spec) + 1);
    char *opt = strchr(buf, ',');
    if (opt)
        *opt++ = '\0';
    if (strlen(buf) >= cap)
        return vl_ini_fail(err, VL_ERR_RANGE, &w, "device path longer than %zu bytes", cap - 1);
    memcpy(device, buf, strlen(buf) + 1);
    /* options are applied to a copy: a bad one leaves the board as it was */
    vl_board *tmp = malloc(sizeof *tmp);
    if (!tmp)
        return vl_ini_fail(err, VL_ERR_NOMEM, &w, "out of memory");
    *tmp = *b;
    int rc = 0;
    while (opt && rc == 0) {
        char *next = strchr(opt, ',');
        if (next)
            *next++ = '\0';
        char *eq = strchr(opt, '=');
        if (eq)
            *eq = '\0';
        const char *name = !strcmp(opt, "format") ? "pixel_format" : opt;
        if (!eq || !*opt || !strcmp(opt, "device"))
            rc = vl_ini_fail(err, VL_ERR_FORMAT, &w,
                             "option '%.64s': expected input=NAME|N, format=F, marker=on|off or "
                             "ctrl=NAME=VALUE",
                             opt);
        else {
            ctx cx = {err, {"--source", 0, NULL, opt}};
            int k = -1;
            for (int i = 0; i < N_KEYS && k < 0; i++)
                if (!strcmp(keys[i].section, "source") && !strcmp(keys[i].name, name))
                    k = i;
            rc = k >= 0 ? keys[k].set(&cx, tmp, eq + 1)
                        : vl_ini_fail(err, VL_ERR_FORMAT, &w,
                                      "unknown option '%.64s' (input, format, marker, ctrl)", opt);
        }
        opt = next;
    }
    if (rc == 0)
        *b = *tmp;
    free(tmp);
    return rc;
}
