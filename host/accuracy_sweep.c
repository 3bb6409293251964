/* The settings `voxlum accuracy` sweeps, built as modified copies of the scene's render section. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include "accuracy_sweep.h"

static const double full_steps_vox[] = {2, 1, 0.5, 0.25, 0.125};
static const double quick_steps_vox[] = {2, 0.5, 0.125};
static const double terminations[] = {0, 0.002, 0.01, 0.05};

const char *vl_acc_kind_name(vl_acc_kind k)
{
    static const char *names[] = {"base", "grid", "one", "combo", "effects"};
    return k < VL_ACC_KIND_COUNT ? names[k] : "?";
}

const char *vl_acc_precision_name(vl_precision p)
{
    return p == VL_PRECISION_FAST ? "fast" : p == VL_PRECISION_BALANCED ? "balanced" : "high";
}

const char *vl_acc_interpolation_name(vl_interpolation i)
{
    return i == VL_NEAREST ? "nearest" : "trilinear";
}

const char *vl_acc_algorithm_name(vl_algorithm a)
{
    return a == VL_SHELLS ? "shells" : "raycast";
}

const char *vl_acc_switch_name(int on)
{
    return on ? "on" : "off";
}

int vl_acc_same_setting(const vl_scene_render *a, const vl_scene_render *b)
{
    return a->step_vox == b->step_vox && a->precision == b->precision &&
           a->interpolation == b->interpolation && a->termination == b->termination &&
           !a->jitter == !b->jitter && !a->preintegrated == !b->preintegrated &&
           a->algorithm == b->algorithm && !a->skip_empty == !b->skip_empty;
}

/* Appends " text" (no space first) to buf, truncating safely. */
static void append(char *buf, size_t len, size_t *n, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static void append(char *buf, size_t len, size_t *n, const char *fmt, ...)
{
    if (*n + 1 >= len)
        return;
    if (*n)
        buf[(*n)++] = ' ';
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(buf + *n, len - *n, fmt, ap);
    va_end(ap);
    if (k > 0)
        *n = *n + (size_t)k < len ? *n + (size_t)k : len - 1;
}

/* "key=value" for every swept key in which r differs from the base, or "base". */
static void make_label(const vl_scene_render *base, const vl_scene_render *r, char *buf, size_t len)
{
    size_t n = 0;
    buf[0] = 0;
    if (r->step_vox != base->step_vox)
        append(buf, len, &n, "step=%g", r->step_vox);
    if (r->precision != base->precision)
        append(buf, len, &n, "precision=%s", vl_acc_precision_name(r->precision));
    if (r->interpolation != base->interpolation)
        append(buf, len, &n, "interpolation=%s", vl_acc_interpolation_name(r->interpolation));
    if (r->termination != base->termination)
        append(buf, len, &n, "termination=%g", r->termination);
    if (!r->jitter != !base->jitter)
        append(buf, len, &n, "jitter=%s", vl_acc_switch_name(r->jitter));
    if (!r->preintegrated != !base->preintegrated)
        append(buf, len, &n, "preintegrated=%s", vl_acc_switch_name(r->preintegrated));
    if (r->algorithm != base->algorithm)
        append(buf, len, &n, "algorithm=%s", vl_acc_algorithm_name(r->algorithm));
    if (!r->skip_empty != !base->skip_empty)
        append(buf, len, &n, "skip=%s", vl_acc_switch_name(r->skip_empty));
    if (!n)
        snprintf(buf, len, "base");
}

typedef struct {
    const vl_scene_render *base;
    vl_acc_setting *out;
    int n, max;
} sweep;

static void add(sweep *sw, vl_acc_kind kind, const vl_scene_render *r)
{
    for (int i = 0; i < sw->n; i++)
        if (vl_acc_same_setting(&sw->out[i].render, r))
            return;
    if (sw->n >= sw->max)
        return;
    vl_acc_setting *s = &sw->out[sw->n++];
    s->kind = kind;
    s->render = *r;
    make_label(sw->base, r, s->label, sizeof s->label);
}

static void add_grid(sweep *sw, const double *steps, int n_steps, int all_precisions)
{
    for (int i = 0; i < n_steps; i++)
        for (int p = VL_PRECISION_FAST; p <= VL_PRECISION_HIGH; p++) {
            if (!all_precisions && p != VL_PRECISION_HIGH)
                continue;
            vl_scene_render r = *sw->base;
            r.step_vox = steps[i];
            r.precision = (vl_precision)p;
            add(sw, VL_ACC_GRID, &r);
        }
}

/* One factor at a time (step and precision are the grid's). */
static void add_one_factor(sweep *sw, int quick)
{
    vl_scene_render r = *sw->base;
    r.interpolation = sw->base->interpolation == VL_NEAREST ? VL_TRILINEAR : VL_NEAREST;
    add(sw, VL_ACC_ONE, &r);
    for (int i = 0; i < (int)(sizeof terminations / sizeof terminations[0]); i++) {
        if (quick && terminations[i] != 0.05)
            continue;
        r = *sw->base;
        r.termination = terminations[i];
        add(sw, VL_ACC_ONE, &r);
    }
    r = *sw->base;
    r.jitter = !sw->base->jitter;
    add(sw, VL_ACC_ONE, &r);
    r = *sw->base;
    r.preintegrated = !sw->base->preintegrated;
    add(sw, VL_ACC_ONE, &r);
    r = *sw->base;
    r.algorithm = sw->base->algorithm == VL_SHELLS ? VL_RAYCAST : VL_SHELLS;
    add(sw, VL_ACC_ONE, &r);
    if (!quick) {
        r = *sw->base;
        r.skip_empty = !sw->base->skip_empty;
        add(sw, VL_ACC_ONE, &r);
    }
}

/* Cheap settings that together might win (large steps rescued by jitter or
 * pre-integration, shells with the cheap preset, everything cheap at once), and the most
 * accurate ones (fine steps without early termination). */
static void add_combos(sweep *sw)
{
    static const struct {
        double step_vox;
        int jitter, preintegrated, shells, fast;
        double termination; /* < 0: the base's */
    } combos[] = {
        {2, 0, 1, 0, 0, -1},   {2, 1, 0, 0, 0, -1},   {2, 1, 1, 0, 0, -1},    {1, 0, 1, 0, 0, -1},
        {1, 1, 0, 0, 0, -1},   {1, 1, 1, 0, 0, -1},   {-1, 0, 0, 1, 1, -1},   {1, 0, 1, 1, 0, -1},
        {1, 0, 0, 0, 1, 0.01}, {0.25, 0, 0, 0, 0, 0}, {0.125, 0, 0, 0, 0, 0},
    };
    for (size_t i = 0; i < sizeof combos / sizeof combos[0]; i++) {
        vl_scene_render r = *sw->base;
        if (combos[i].step_vox > 0)
            r.step_vox = combos[i].step_vox;
        if (combos[i].jitter)
            r.jitter = 1;
        if (combos[i].preintegrated)
            r.preintegrated = 1;
        if (combos[i].shells)
            r.algorithm = VL_SHELLS;
        if (combos[i].fast)
            r.precision = VL_PRECISION_FAST;
        if (combos[i].termination >= 0)
            r.termination = combos[i].termination;
        add(sw, VL_ACC_COMBO, &r);
    }
}

int vl_acc_sweep(const vl_scene_render *base, int quick, vl_acc_setting *out, int max)
{
    sweep sw = {base, out, 0, max};
    add(&sw, VL_ACC_BASE, base);
    if (quick) {
        add_grid(&sw, quick_steps_vox, 3, 0);
        vl_scene_render r = *base;
        r.precision = VL_PRECISION_FAST;
        add(&sw, VL_ACC_GRID, &r);
        add_one_factor(&sw, 1);
    } else {
        add_grid(&sw, full_steps_vox, 5, 1);
        add_one_factor(&sw, 0);
        add_combos(&sw);
    }
    return sw.n;
}

/* ---- the effects' settings ---- */

static const uint32_t gradient_bits[] = {2, 4, 6, 8};
static const uint32_t light_grids[] = {1, 2, 4};
static const double effect_steps_vox[] = {1, 0.5, 0.25, 0.125};

static int same_effects(const vl_acc_setting *a, const vl_scene_render *r,
                        const vl_scene_effects *e)
{
    return vl_acc_same_setting(&a->render, r) && a->effects.gradient_bits == e->gradient_bits &&
           a->effects.light_grid == e->light_grid;
}

static void add_effect(vl_acc_setting *out, int *n, int max, const vl_scene *base,
                       const vl_scene_render *r, const vl_scene_effects *e)
{
    for (int i = 0; i < *n; i++)
        if (same_effects(&out[i], r, e))
            return;
    if (*n >= max)
        return;
    vl_acc_setting *s = &out[(*n)++];
    s->kind = VL_ACC_EFFECTS;
    s->render = *r;
    s->effects = *e;
    make_label(&base->render, r, s->label, sizeof s->label);
    size_t len = strcmp(s->label, "base") ? strlen(s->label) : 0;
    s->label[len] = 0;
    if (e->gradient_bits != base->effects.gradient_bits)
        append(s->label, sizeof s->label, &len, "gradient_bits=%u", (unsigned)e->gradient_bits);
    if (e->light_grid != base->effects.light_grid)
        append(s->label, sizeof s->label, &len, "light_grid=%u", (unsigned)e->light_grid);
    if (!len)
        snprintf(s->label, sizeof s->label, "base");
}

int vl_acc_sweep_scene(const vl_scene *base, int quick, vl_acc_setting *out, int max)
{
    int n = vl_acc_sweep(&base->render, quick, out, max);
    for (int i = 0; i < n; i++)
        out[i].effects = base->effects;
    const vl_scene_effects *fx = &base->effects;
    int n_steps = quick ? 2 : 4;
    for (int k = 0; k < n_steps; k++) {
        vl_scene_render r = base->render;
        r.step_vox = effect_steps_vox[quick ? 2 * k + 1 : k];
        for (size_t b = 0; fx->shading && b < sizeof gradient_bits / sizeof gradient_bits[0]; b++) {
            vl_scene_effects e = *fx;
            e.gradient_bits = gradient_bits[b];
            add_effect(out, &n, max, base, &r, &e);
        }
        for (size_t g = 0; fx->scattering && g < sizeof light_grids / sizeof light_grids[0]; g++) {
            vl_scene_effects e = *fx;
            e.light_grid = light_grids[g];
            add_effect(out, &n, max, base, &r, &e);
        }
    }
    return n;
}
