/* The knob mapping: its [knobs] configuration, parameters under steps, limits and
 * acceleration, and the transfer function those parameters give. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "knob.h"
#include "vl_error.h"
#include "vl_ini.h"
#include "vl_limits.h"

static const char *const param_names[VL_PARAM_COUNT] = {
    "opacity_scale", "window_centre", "window_width",  "threshold",
    "preset",        "azimuth_deg",   "elevation_deg",
};

static const char *const action_names[VL_ACTION_COUNT] = {
    "none",
    "preset_next",
    "preset_prev",
    "reset",
};

const char *vl_knob_param_name(vl_knob_param p)
{
    return (unsigned)p < VL_PARAM_COUNT ? param_names[p] : "?";
}

const char *vl_knob_action_name(vl_knob_action a)
{
    return (unsigned)a < VL_ACTION_COUNT ? action_names[a] : "?";
}

static int lookup(const char *const *names, int n, const char *s)
{
    for (int i = 0; i < n; i++)
        if (!strcmp(names[i], s))
            return i;
    return -1;
}

void vl_knob_config_defaults(vl_knob_config *c)
{
    memset(c, 0, sizeof *c);
    c->hid_rescan_ms = 1000;
    c->n_presets = 1;
}

/* ---- parsing ------------------------------------------------------------------------ */

typedef struct {
    vl_err *err;
    vl_ini_where w; /* the messages below name the key's parts themselves */
} cfg_ctx;

static int fail(cfg_ctx *cx, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int fail(cfg_ctx *cx, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vl_ini_vfail(cx->err, VL_ERR_FORMAT, &cx->w, fmt, ap);
    va_end(ap);
    return VL_ERR_FORMAT;
}

/* Limits on the mapping's numbers, so that no turn, however large or fast, can take a
 * parameter out of double range (src/vl_limits.h for the values a scene may hold). */
#define KNOB_VALUE_MAX VL_DATA_ABS_MAX /* min, max, initial, step */
#define KNOB_ACCEL_MAX 100.0           /* a burst moves at most 101 times as far */
#define KNOB_ACCEL_MS_MAX 10000.0

static int parse_double(const char *s, double *out)
{
    char *end;
    double v = strtod(s, &end);
    if (end == s || *end || !isfinite(v))
        return -1;
    *out = v;
    return 0;
}

static int parse_long(const char *s, long lo, long hi, long *out)
{
    char *end;
    long v = strtol(s, &end, 0);
    if (end == s || *end || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

int vl_knob_hid_match_parse(const char *s, vl_knob_hid_match *m)
{
    unsigned a, b;
    char tail;
    memset(m, 0, sizeof *m);
    if (!strcmp(s, "any")) {
        m->kind = VL_HID_MATCH_ANY;
        return 0;
    }
    if (sscanf(s, "usage:%x:%x%c", &a, &b, &tail) == 2 && a <= 0xffff && b <= 0xffff) {
        m->kind = VL_HID_MATCH_USAGE;
        m->usage = VL_HID_USAGE(a, b);
        return 0;
    }
    if (sscanf(s, "%x:%x%c", &a, &b, &tail) == 2 && a <= 0xffff && b <= 0xffff) {
        m->kind = VL_HID_MATCH_ID;
        m->vid = (uint16_t)a;
        m->pid = (uint16_t)b;
        return 0;
    }
    return -1;
}

/* "v r g b a, v r g b a, ...": five numbers per point, points in value order. */
static int parse_points(cfg_ctx *cx, const char *s, vl_scene_transfer *tf)
{
    tf->n_points = 0;
    if (tf->unit_vox <= 0)
        tf->unit_vox = 1;
    const char *p = s;
    while (*p) {
        double v[5];
        for (int k = 0; k < 5; k++) {
            char *end;
            v[k] = strtod(p, &end);
            if (end == p || !isfinite(v[k]))
                return fail(cx, "preset: expected 5 numbers per point (value r g b opacity)");
            p = end;
        }
        while (*p == ' ' || *p == '\t')
            p++;
        if (*p == ',' || *p == ';')
            p++;
        else if (*p)
            return fail(cx, "preset: points are separated by ','");
        while (*p == ' ' || *p == '\t')
            p++;
        if (tf->n_points >= VL_TF_MAX_POINTS - 2)
            return fail(cx, "preset: at most %d points", VL_TF_MAX_POINTS - 2);
        for (int k = 1; k < 5; k++)
            if (v[k] < 0 || v[k] > 1)
                return fail(cx, "preset: colour and opacity must lie in 0..1");
        if (tf->n_points && v[0] < tf->points[tf->n_points - 1].value)
            return fail(cx, "preset: point values must not decrease");
        vl_tf_point *pt = &tf->points[tf->n_points++];
        pt->value = v[0];
        pt->r = v[1];
        pt->g = v[2];
        pt->b = v[3];
        pt->opacity = v[4];
    }
    if (!tf->n_points)
        return fail(cx, "preset: no points");
    return VL_OK;
}

static vl_knob_turn_binding *turn_binding(vl_knob_config *c, unsigned knob)
{
    for (int i = 0; i < c->n_turns; i++)
        if (c->turns[i].knob == knob)
            return &c->turns[i];
    if (c->n_turns >= VL_KNOB_MAX_TURNS)
        return NULL;
    vl_knob_turn_binding *b = &c->turns[c->n_turns++];
    memset(b, 0, sizeof *b);
    b->knob = (uint16_t)knob;
    b->param = VL_PARAM_COUNT; /* unset until "knob.N = param" */
    b->accel_ms = 40;
    return b;
}

static vl_knob_encoder *encoder(vl_knob_config *c, unsigned idx)
{
    while (c->n_encoders <= (int)idx) {
        vl_knob_encoder *e = &c->encoders[c->n_encoders];
        memset(e, 0, sizeof *e);
        strcpy(e->chip, "gpiochip0");
        e->line_a = 0;
        e->line_b = 1;
        e->line_button = -1;
        e->steps = VL_QUAD_FULL_STEP;
        e->knob = (uint16_t)c->n_encoders;
        e->button_active_low = VL_BUTTON_AUTO;
        e->debounce_us = 5000;
        c->n_encoders++;
    }
    return &c->encoders[idx];
}

static int set_limit(cfg_ctx *cx, vl_knob_limit *l, const char *field, const char *val)
{
    double v;
    if (!strcmp(field, "wrap")) {
        long w;
        if (parse_long(val, 0, 1, &w))
            return fail(cx, "wrap: expected 0 or 1");
        l->wrap = (uint8_t)w;
        return VL_OK;
    }
    if (parse_double(val, &v))
        return fail(cx, "%s: expected a number, got '%.64s'", field, val);
    if (fabs(v) > KNOB_VALUE_MAX)
        return fail(cx, "%s: %g is outside -%g..%g", field, v, KNOB_VALUE_MAX, KNOB_VALUE_MAX);
    if (!strcmp(field, "min")) {
        l->min = v;
        l->has_min = 1;
    } else if (!strcmp(field, "max")) {
        l->max = v;
        l->has_max = 1;
    } else if (!strcmp(field, "initial")) {
        l->initial = v;
        l->has_initial = 1;
    } else if (!strcmp(field, "step")) {
        if (v <= 0)
            return fail(cx, "step: must be positive");
        l->step = v;
        l->has_step = 1;
    } else
        return fail(cx, "unknown key '.%s' (min, max, initial, step, wrap)", field);
    return VL_OK;
}

static int set_encoder(cfg_ctx *cx, vl_knob_encoder *e, const char *f, const char *val)
{
    long v;
    if (!strcmp(f, "chip")) {
        if (strlen(val) >= sizeof e->chip || !*val)
            return fail(cx, "chip: name too long or empty");
        strcpy(e->chip, val);
    } else if (!strcmp(f, "a") || !strcmp(f, "b") || !strcmp(f, "button")) {
        if (parse_long(val, !strcmp(f, "button") ? -1 : 0, 4095, &v))
            return fail(cx, "%s: expected a line offset", f);
        if (*f == 'a')
            e->line_a = (int)v;
        else if (*f == 'b' && f[1] == 0)
            e->line_b = (int)v;
        else
            e->line_button = (int)v;
    } else if (!strcmp(f, "mode")) {
        if (!strcmp(val, "full"))
            e->steps = VL_QUAD_FULL_STEP;
        else if (!strcmp(val, "half"))
            e->steps = VL_QUAD_HALF_STEP;
        else
            return fail(cx, "mode: full or half");
    } else if (!strcmp(f, "knob")) {
        if (parse_long(val, 0, 65535, &v))
            return fail(cx, "knob: expected 0..65535");
        e->knob = (uint16_t)v;
    } else if (!strcmp(f, "button_active_low") && !strcmp(val, "auto")) {
        e->button_active_low = VL_BUTTON_AUTO;
    } else if (!strcmp(f, "invert") || !strcmp(f, "button_active_low")) {
        if (parse_long(val, 0, 1, &v))
            return fail(cx, "%s: expected 0 or 1%s", f, *f == 'b' ? " or auto" : "");
        if (*f == 'i')
            e->invert = (uint8_t)v;
        else
            e->button_active_low = (uint8_t)v;
    } else if (!strcmp(f, "debounce_ms")) {
        double ms;
        if (parse_double(val, &ms) || ms < 0 || ms > 1000)
            return fail(cx, "debounce_ms: expected 0..1000");
        e->debounce_us = (uint32_t)(ms * 1000 + 0.5);
    } else
        return fail(cx, "unknown encoder key '%s'", f);
    return VL_OK;
}

static int set_turn(cfg_ctx *cx, vl_knob_config *c, unsigned knob, const char *f, const char *val)
{
    vl_knob_turn_binding *b = turn_binding(c, knob);
    double v;
    long l;
    if (!b)
        return fail(cx, "too many knob bindings (at most %d)", VL_KNOB_MAX_TURNS);
    if (!f) {
        int p = lookup(param_names, VL_PARAM_COUNT, val);
        if (p < 0)
            return fail(cx, "unknown parameter '%s'", val);
        b->param = (uint8_t)p;
    } else if (!strcmp(f, "invert")) {
        if (parse_long(val, 0, 1, &l))
            return fail(cx, "invert: expected 0 or 1");
        b->invert = (uint8_t)l;
    } else if (parse_double(val, &v) || v < 0) {
        return fail(cx, "%s: expected a number >= 0", f);
    } else if (!strcmp(f, "step")) {
        if (v > KNOB_VALUE_MAX)
            return fail(cx, "step: %g is more than %g", v, KNOB_VALUE_MAX);
        b->step = v;
    } else if (!strcmp(f, "accel")) {
        if (v > KNOB_ACCEL_MAX)
            return fail(cx, "accel: %g is more than %g", v, KNOB_ACCEL_MAX);
        b->accel = v;
    } else if (!strcmp(f, "accel_ms")) {
        if (v > KNOB_ACCEL_MS_MAX)
            return fail(cx, "accel_ms: %g is more than %g", v, KNOB_ACCEL_MS_MAX);
        b->accel_ms = v;
    } else
        return fail(cx, "unknown knob key '%s' (step, accel, accel_ms, invert)", f);
    return VL_OK;
}

static int set_button(cfg_ctx *cx, vl_knob_config *c, unsigned knob, unsigned button,
                      const char *val)
{
    int a = lookup(action_names, VL_ACTION_COUNT, val);
    if (a < 0)
        return fail(cx, "unknown action '%s' (preset_next, preset_prev, reset, none)", val);
    for (int i = 0; i < c->n_buttons; i++)
        if (c->buttons[i].knob == knob && c->buttons[i].button == button) {
            c->buttons[i].action = (uint8_t)a;
            return VL_OK;
        }
    if (c->n_buttons >= VL_KNOB_MAX_BUTTONS)
        return fail(cx, "too many button bindings (at most %d)", VL_KNOB_MAX_BUTTONS);
    vl_knob_button_binding *b = &c->buttons[c->n_buttons++];
    b->knob = (uint16_t)knob;
    b->button = (uint8_t)button;
    b->action = (uint8_t)a;
    return VL_OK;
}

/* Splits "a.b.c" in place into at most 4 parts. */
static int split_key(char *key, char **part)
{
    int n = 0;
    for (char *p = key; n < 4;) {
        part[n++] = p;
        p = strchr(p, '.');
        if (!p)
            break;
        *p++ = 0;
    }
    return n;
}

static int index_of(const char *s, long max, long *out)
{
    return parse_long(s, 0, max, out) == 0 && s[0] >= '0' && s[0] <= '9' ? 0 : -1;
}

static int set_key(cfg_ctx *cx, vl_knob_config *c, char *key, const char *val)
{
    char *part[4] = {0};
    int n = split_key(key, part);
    long i, j;
    int p = lookup(param_names, VL_PARAM_COUNT, part[0]);
    if (p >= 0 && n == 2 && !(part[1][0] >= '0' && part[1][0] <= '9'))
        return set_limit(cx, &c->limits[p], part[1], val);
    if (!strcmp(part[0], "hid")) {
        if (n == 2 && !strcmp(part[1], "rescan_ms")) {
            if (parse_long(val, 10, 600000, &i))
                return fail(cx, "hid.rescan_ms: expected 10..600000");
            c->hid_rescan_ms = (uint32_t)i;
            return VL_OK;
        }
        i = 0;
        if (n >= 2 && index_of(part[1], VL_KNOB_MAX_HID - 1, &i))
            return fail(cx, "hid: index 0..%d", VL_KNOB_MAX_HID - 1);
        if (i > c->n_hid)
            return fail(cx, "hid.%ld before hid.%d", i, c->n_hid);
        if (n <= 2) {
            vl_knob_hid_match m;
            if (vl_knob_hid_match_parse(val, &m))
                return fail(cx, "hid: expected any, VID:PID or usage:PAGE:ID, got '%s'", val);
            if (i < c->n_hid)
                m.knob_base = c->hid[i].knob_base;
            c->hid[i] = m;
            if (i == c->n_hid)
                c->n_hid++;
            return VL_OK;
        }
        if (n == 3 && !strcmp(part[2], "knob") && i < c->n_hid) {
            if (parse_long(val, 0, 65535, &j))
                return fail(cx, "knob: expected 0..65535");
            c->hid[i].knob_base = (uint16_t)j;
            return VL_OK;
        }
        return fail(cx, "unknown hid key (hid.N = match, hid.N.knob, hid.rescan_ms)");
    }
    if (!strcmp(part[0], "encoder") && n == 3) {
        if (index_of(part[1], VL_KNOB_MAX_ENCODERS - 1, &i))
            return fail(cx, "encoder: index 0..%d", VL_KNOB_MAX_ENCODERS - 1);
        return set_encoder(cx, encoder(c, (unsigned)i), part[2], val);
    }
    if (!strcmp(part[0], "knob") && (n == 2 || n == 3)) {
        if (index_of(part[1], 65535, &i))
            return fail(cx, "knob: id 0..65535");
        return set_turn(cx, c, (unsigned)i, n == 3 ? part[2] : NULL, val);
    }
    if (!strcmp(part[0], "button") && (n == 2 || n == 3)) {
        j = 0;
        if (index_of(part[1], 65535, &i) || (n == 3 && index_of(part[2], 255, &j)))
            return fail(cx, "button: button.KNOB or button.KNOB.N");
        return set_button(cx, c, (unsigned)i, (unsigned)j, val);
    }
    if (!strcmp(part[0], "preset") && (n == 2 || n == 3)) {
        if (index_of(part[1], VL_KNOB_MAX_PRESETS - 1, &i))
            return fail(cx, "preset: index 0..%d", VL_KNOB_MAX_PRESETS - 1);
        vl_scene_transfer *tf = &c->presets[i];
        if (n == 3) {
            double u;
            if (strcmp(part[2], "unit_vox") || parse_double(val, &u) || u <= 0)
                return fail(cx, "preset.N.unit_vox: expected a positive number");
            tf->unit_vox = u;
            return VL_OK;
        }
        int rc = parse_points(cx, val, tf);
        if (rc)
            return rc;
        if (i == 0)
            c->has_preset0 = 1;
        if (i + 1 > c->n_presets)
            c->n_presets = (int)i + 1;
        return VL_OK;
    }
    return fail(cx, "unknown key '%s'", part[0]);
}

static int check_config(cfg_ctx *cx, const vl_knob_config *c)
{
    for (int i = 0; i < c->n_turns; i++)
        if (c->turns[i].param >= VL_PARAM_COUNT)
            return fail(cx, "knob.%u: settings given but no parameter", c->turns[i].knob);
    for (int i = 1; i < c->n_presets; i++)
        if (c->presets[i].n_points == 0)
            return fail(cx, "preset.%d missing (presets are numbered from 1 without gaps)", i);
    for (int i = 0; i < VL_PARAM_COUNT; i++) {
        const vl_knob_limit *l = &c->limits[i];
        if (l->has_min && l->has_max && l->min >= l->max)
            return fail(cx, "%s: min must be below max", param_names[i]);
    }
    return VL_OK;
}

int vl_knob_config_key(void *config, const vl_ini_item *it, const vl_ini_where *w, vl_err *err)
{
    cfg_ctx cx = {err, *w};
    cx.w.key = NULL;
    return set_key(&cx, config, it->key, it->value);
}

int vl_knob_config_check(const vl_knob_config *c, const char *name, vl_err *err)
{
    cfg_ctx cx = {err, {name ? name : "knobs", 0, NULL, NULL}};
    return check_config(&cx, c);
}

static void copy_message(const vl_err *e, char *err, size_t err_len)
{
    if (err && err_len)
        snprintf(err, err_len, "%s", e->msg);
}

/* Keys before any header and those of [knobs] are the mapping's; other sections are
 * another reader's (a board or scene file given as the knob file). */
int vl_knob_config_parse(vl_knob_config *c, const char *text, size_t len, const char *name,
                         char *err, size_t err_len)
{
    vl_ini_lexer *lx = malloc(sizeof *lx);
    vl_ini_item it;
    vl_err e = {{0}};
    int rc;

    if (err && err_len)
        err[0] = 0;
    if (!name)
        name = "knobs";
    if (!lx) {
        copy_message(&(vl_err){"out of memory"}, err, err_len);
        return VL_ERR_NOMEM;
    }
    vl_ini_init(lx, text, len, name);
    while ((rc = vl_ini_next(lx, &it, &e)) == 1) {
        if (it.kind != VL_INI_KEY || (it.section && strcmp(it.section, "knobs") != 0))
            continue;
        vl_ini_where w = vl_ini_where_of(lx, &it);
        rc = vl_knob_config_key(c, &it, &w, &e);
        if (rc)
            break;
    }
    free(lx);
    if (rc == 0)
        rc = vl_knob_config_check(c, name, &e);
    if (rc)
        copy_message(&e, err, err_len);
    return rc;
}

int vl_knob_config_set(vl_knob_config *c, const char *assignment, char *err, size_t err_len)
{
    return vl_knob_config_parse(c, assignment, strlen(assignment), "--knob", err, err_len);
}

/* ---- the mapping ------------------------------------------------------------------- */

static void span(const vl_scene_transfer *tf, double *lo, double *hi)
{
    *lo = tf->n_points ? tf->points[0].value : 0;
    *hi = tf->n_points ? tf->points[tf->n_points - 1].value : 0;
}

static void set_default(vl_knob_limit *l, double min, double max, double initial, double step,
                        int wrap)
{
    l->min = min;
    l->max = max;
    l->initial = initial;
    l->step = step;
    l->wrap = (uint8_t)wrap;
}

static double clamp_or_wrap(const vl_knob_limit *l, double v)
{
    if (!isfinite(v))
        v = v > 0 ? l->max : l->min; /* NaN: the minimum, never NaN onwards */
    if (l->wrap) {
        double r = l->max - l->min;
        double x = fmod(v - l->min, r);
        if (x < 0)
            x += r;
        return l->min + x;
    }
    return v < l->min ? l->min : v > l->max ? l->max : v;
}

static double param_get(const vl_knob_params *p, int i)
{
    switch (i) {
    case VL_PARAM_OPACITY_SCALE:
        return p->opacity_scale;
    case VL_PARAM_WINDOW_CENTRE:
        return p->window_centre;
    case VL_PARAM_WINDOW_WIDTH:
        return p->window_width;
    case VL_PARAM_THRESHOLD:
        return p->threshold;
    case VL_PARAM_PRESET:
        return p->preset;
    case VL_PARAM_AZIMUTH_DEG:
        return p->azimuth_deg;
    default:
        return p->elevation_deg;
    }
}

static void param_set(vl_knob_params *p, int i, double v)
{
    switch (i) {
    case VL_PARAM_OPACITY_SCALE:
        p->opacity_scale = v;
        break;
    case VL_PARAM_WINDOW_CENTRE:
        p->window_centre = v;
        break;
    case VL_PARAM_WINDOW_WIDTH:
        p->window_width = v;
        break;
    case VL_PARAM_THRESHOLD:
        p->threshold = v;
        break;
    case VL_PARAM_PRESET:
        p->preset = (int)v;
        break;
    case VL_PARAM_AZIMUTH_DEG:
        p->azimuth_deg = v;
        break;
    default:
        p->elevation_deg = v;
        break;
    }
}

static unsigned change_bit(int param)
{
    return param >= VL_PARAM_AZIMUTH_DEG ? VL_KNOB_CHANGED_CAMERA : VL_KNOB_CHANGED_TF;
}

void vl_knob_map_init(vl_knob_map *m, const vl_knob_config *cfg, const vl_scene *scene)
{
    memset(m, 0, sizeof *m);
    m->cfg = *cfg;
    if (!m->cfg.has_preset0)
        m->cfg.presets[0] = scene->transfer;
    for (int i = 1; i < m->cfg.n_presets; i++)
        if (m->cfg.presets[i].unit_vox <= 0)
            m->cfg.presets[i].unit_vox = scene->transfer.unit_vox;
    double lo, hi;
    span(&m->cfg.presets[0], &lo, &hi);
    double w = hi - lo, unit = w > 0 ? w : 1;
    vl_knob_limit *l = m->lim;
    set_default(&l[VL_PARAM_OPACITY_SCALE], 0, 8, 1, 0.05, 0);
    set_default(&l[VL_PARAM_WINDOW_CENTRE], lo - unit, hi + unit, (lo + hi) / 2, unit / 100, 0);
    set_default(&l[VL_PARAM_WINDOW_WIDTH], unit / 100, 4 * unit, w > 0 ? w : 1, unit / 100, 0);
    set_default(&l[VL_PARAM_THRESHOLD], lo, hi, lo, unit / 100, 0);
    set_default(&l[VL_PARAM_PRESET], 0, m->cfg.n_presets, 0, 1, 1);
    set_default(&l[VL_PARAM_AZIMUTH_DEG], 0, 360, scene->camera.azimuth_deg, 5, 1);
    set_default(&l[VL_PARAM_ELEVATION_DEG], -90, 90, scene->camera.elevation_deg, 5, 0);
    for (int i = 0; i < VL_PARAM_COUNT; i++) {
        const vl_knob_limit *c = &cfg->limits[i];
        if (i == VL_PARAM_PRESET)
            continue; /* its range is the preset list */
        if (c->has_min)
            l[i].min = c->min;
        if (c->has_max)
            l[i].max = c->max;
        if (c->has_step)
            l[i].step = c->step;
        if (c->has_initial)
            l[i].initial = c->initial;
        else if (i == VL_PARAM_THRESHOLD && c->has_min)
            l[i].initial = c->min;
        if (c->wrap || c->has_min || c->has_max)
            l[i].wrap = c->wrap;
        double cap = i >= VL_PARAM_AZIMUTH_DEG ? VL_ANGLE_MAX_DEG : 2 * VL_DATA_ABS_MAX;
        l[i].min = fmin(fmax(l[i].min, -cap), cap); /* angles stay where a scene may hold them */
        l[i].max = fmin(fmax(l[i].max, -cap), cap);
        if (!(l[i].max > l[i].min)) {
            double gap = fmax(1, fabs(l[i].min) * 1e-9);
            if (l[i].min + gap <= cap)
                l[i].max = l[i].min + gap;
            else
                l[i].min = l[i].max - gap;
        }
        param_set(&m->initial, i, clamp_or_wrap(&l[i], l[i].initial));
    }
    if (cfg->limits[VL_PARAM_PRESET].has_initial)
        m->initial.preset = (int)clamp_or_wrap(&l[VL_PARAM_PRESET],
                                               floor(cfg->limits[VL_PARAM_PRESET].initial));
    m->p = m->initial;
    m->changed = VL_KNOB_CHANGED_TF | VL_KNOB_CHANGED_CAMERA; /* nothing built yet */
}

static unsigned set_param(vl_knob_map *m, int param, double v)
{
    v = clamp_or_wrap(&m->lim[param], v);
    if (v == param_get(&m->p, param))
        return 0;
    param_set(&m->p, param, v);
    return change_bit(param);
}

static unsigned feed_turn(vl_knob_map *m, int idx, const vl_knob_event *e)
{
    vl_knob_turn_binding *b = &m->cfg.turns[idx];
    double delta = b->invert ? -(double)e->delta : (double)e->delta;
    if (b->param == VL_PARAM_PRESET) {
        int n = m->cfg.n_presets;
        /* delta reduced first: preset + INT32_MAX would overflow a 32-bit long */
        long step = (long)fmod(delta, (double)n);
        int p = (int)(((long)m->p.preset + step) % n + n) % n;
        if (p == m->p.preset)
            return 0;
        m->p.preset = p;
        return VL_KNOB_CHANGED_TF;
    }
    /* Acceleration: detents closer together than accel_ms move further, up to 1 + accel
     * times as far when they come at once. */
    double gain = 1;
    uint64_t last = m->last_turn_us[idx];
    double dt_ms = last && e->time_us >= last ? (double)(e->time_us - last) / 1000.0 : INFINITY;
    if (b->accel > 0 && b->accel_ms > 0 && dt_ms < b->accel_ms)
        gain = 1 + b->accel * (1 - dt_ms / b->accel_ms);
    m->last_turn_us[idx] = e->time_us;
    double step = b->step > 0 ? b->step : m->lim[b->param].step;
    const vl_knob_limit *l = &m->lim[b->param];
    /* A move longer than the range lands at an end (or, wrapping, anywhere in it): cut it
     * there, so that 2^31 detents of a 1e38 step stay finite and wrap without losing all
     * precision to fmod of an enormous number. */
    double range = l->max - l->min, move = delta * step * gain;
    if (!(fabs(move) <= range))
        move = l->wrap ? fmod(move, range) : (move > 0 ? range : -range);
    return set_param(m, b->param, param_get(&m->p, b->param) + move);
}

static unsigned feed_action(vl_knob_map *m, int action)
{
    int n = m->cfg.n_presets;
    switch (action) {
    case VL_ACTION_PRESET_NEXT:
    case VL_ACTION_PRESET_PREV: {
        int p = (m->p.preset + (action == VL_ACTION_PRESET_NEXT ? 1 : n - 1)) % n;
        if (p == m->p.preset)
            return 0;
        m->p.preset = p;
        return VL_KNOB_CHANGED_TF;
    }
    case VL_ACTION_RESET: {
        unsigned bits = 0;
        for (int i = 0; i < VL_PARAM_COUNT; i++)
            if (param_get(&m->p, i) != param_get(&m->initial, i))
                bits |= change_bit(i);
        m->p = m->initial;
        return bits;
    }
    default:
        return 0;
    }
}

unsigned vl_knob_map_feed(vl_knob_map *m, const vl_knob_event *e)
{
    unsigned bits = 0;
    if (e->kind == VL_KNOB_TURN) {
        if (e->button == 0)
            for (int i = 0; i < m->cfg.n_turns; i++)
                if (m->cfg.turns[i].knob == e->knob)
                    bits |= feed_turn(m, i, e);
    } else if (e->kind == VL_KNOB_PRESS) {
        for (int i = 0; i < m->cfg.n_buttons; i++)
            if (m->cfg.buttons[i].knob == e->knob && m->cfg.buttons[i].button == e->button)
                bits |= feed_action(m, m->cfg.buttons[i].action);
    }
    m->changed |= bits;
    return bits;
}

unsigned vl_knob_map_take_changes(vl_knob_map *m)
{
    unsigned bits = m->changed;
    m->changed = 0;
    return bits;
}

static void lerp_point(const vl_tf_point *a, const vl_tf_point *b, double v, vl_tf_point *out)
{
    double t = b->value > a->value ? (v - a->value) / (b->value - a->value) : 0;
    out->value = v;
    out->r = a->r + (b->r - a->r) * t;
    out->g = a->g + (b->g - a->g) * t;
    out->b = a->b + (b->b - a->b) * t;
    out->opacity = a->opacity + (b->opacity - a->opacity) * t;
}

static double clamp_data(double v)
{
    return v > VL_DATA_ABS_MAX    ? VL_DATA_ABS_MAX
           : v < -VL_DATA_ABS_MAX ? -VL_DATA_ABS_MAX
           : v == v               ? v
                                  : 0;
}

static void push_point(vl_scene_transfer *out, const vl_tf_point *p)
{
    if (out->n_points < VL_TF_MAX_POINTS)
        out->points[out->n_points++] = *p;
}

void vl_knob_apply_transfer(const vl_scene_transfer *base, double opacity_scale,
                            double window_centre, double window_width, int threshold_on,
                            double threshold, vl_scene_transfer *out)
{
    vl_scene_transfer tmp = *base; /* base and out may be the same */
    double lo, hi;
    span(base, &lo, &hi);
    double bc = (lo + hi) / 2, k = hi > lo ? window_width / (hi - lo) : 1;
    if (!(k >= 0)) /* a negative width would put the points out of order */
        k = 0;
    threshold = clamp_data(threshold);
    for (int i = 0; i < tmp.n_points; i++) {
        vl_tf_point *p = &tmp.points[i];
        /* clamped (an order-keeping map) to the values a scene may hold */
        p->value = clamp_data(window_centre + (p->value - bc) * k);
        p->opacity *= opacity_scale;
        if (p->opacity > 1)
            p->opacity = 1;
        if (p->opacity < 0)
            p->opacity = 0;
    }
    out->unit_vox = tmp.unit_vox;
    out->n_points = 0;
    int n = tmp.n_points, step_done = !threshold_on || n == 0 || n + 2 > VL_TF_MAX_POINTS;
    for (int i = 0; i <= n; i++) {
        /* The step goes before the first point at or above the threshold. */
        if (!step_done && (i == n || tmp.points[i].value >= threshold)) {
            vl_tf_point at;
            if (i == 0)
                at = tmp.points[0], at.value = threshold;
            else if (i == n)
                at = tmp.points[n - 1], at.value = threshold;
            else
                lerp_point(&tmp.points[i - 1], &tmp.points[i], threshold, &at);
            vl_tf_point clear = at;
            clear.opacity = 0;
            push_point(out, &clear);
            push_point(out, &at);
            step_done = 1;
        }
        if (i == n)
            break;
        vl_tf_point p = tmp.points[i];
        if (threshold_on && p.value < threshold)
            p.opacity = 0;
        push_point(out, &p);
    }
}

void vl_knob_map_transfer(const vl_knob_map *m, vl_scene_transfer *out)
{
    const vl_knob_params *p = &m->p;
    const vl_knob_limit *t = &m->lim[VL_PARAM_THRESHOLD];
    vl_knob_apply_transfer(&m->cfg.presets[p->preset], p->opacity_scale, p->window_centre,
                           p->window_width, p->threshold > t->min, p->threshold, out);
}

void vl_knob_map_scene(const vl_knob_map *m, vl_scene *s)
{
    vl_knob_map_transfer(m, &s->transfer);
    s->camera.azimuth_deg = m->p.azimuth_deg;
    s->camera.elevation_deg = m->p.elevation_deg;
}
