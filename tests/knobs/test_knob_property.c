/* Property: whatever the mapping file says (steps and acceleration at their limits and past
 * them) and whatever the knobs send (2^31 detents at once, bursts, the same timestamp twice),
 * every parameter stays finite and in its range, and the scene it gives is one the
 * renderers accept. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "knob.h"
#include "vl_error.h"
#include "vl_io.h"

static int failures;
static uint64_t rng_state = 0x2545f4914f6cdd1dull;

static uint64_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}

static int pick(int n)
{
    return (int)(rnd() % (uint64_t)n);
}

static double uniform(double lo, double hi)
{
    return lo + (hi - lo) * (double)(rnd() >> 11) / 9007199254740992.0;
}

/* A number for a config key: 0, the limit, just past it, 1e308, or any order of magnitude. */
static double config_number(double limit)
{
    int k = pick(20); /* one in ten past the limit, so most configurations parse */
    if (k == 0)
        return 0;
    if (k <= 4)
        return limit;
    if (k == 5)
        return limit * 1.5;
    if (k == 6)
        return 1e308;
    return pow(10, uniform(-12, log10(limit)));
}

static int32_t extreme_delta(void)
{
    switch (pick(6)) {
    case 0:
        return INT32_MAX;
    case 1:
        return INT32_MIN;
    case 2:
        return 1;
    case 3:
        return -1;
    default:
        return (int32_t)(rnd() >> 32);
    }
}

static const char *const params[] = {"opacity_scale", "window_centre", "window_width", "threshold",
                                     "preset",        "azimuth_deg",   "elevation_deg"};

static void random_config(char *text, size_t cap)
{
    size_t n = 0;
    n += (size_t)snprintf(text + n, cap - n, "[knobs]\n");
    for (int k = 0; k < 4; k++) {
        n += (size_t)snprintf(text + n, cap - n, "knob.%d = %s\n", k, params[pick(7)]);
        if (pick(2))
            n += (size_t)snprintf(text + n, cap - n, "knob.%d.step = %.17g\n", k,
                                  config_number(1e38));
        if (pick(2))
            n += (size_t)snprintf(text + n, cap - n, "knob.%d.accel = %.17g\n", k,
                                  config_number(100));
        if (pick(2))
            n += (size_t)snprintf(text + n, cap - n, "knob.%d.accel_ms = %.17g\n", k,
                                  config_number(10000));
        if (pick(2))
            n += (size_t)snprintf(text + n, cap - n, "knob.%d.invert = 1\n", k);
    }
    for (int i = 0; i < 2; i++) {
        const char *p = params[pick(7)];
        double a = (pick(2) ? -1 : 1) * config_number(1e38);
        double b = (pick(2) ? -1 : 1) * config_number(1e38);
        if (pick(2))
            n += (size_t)snprintf(text + n, cap - n, "%s.min = %.17g\n", p, fmin(a, b));
        if (pick(2))
            n += (size_t)snprintf(text + n, cap - n, "%s.max = %.17g\n", p, fmax(a, b));
        if (pick(3) == 0)
            n += (size_t)snprintf(text + n, cap - n, "%s.wrap = %d\n", p, pick(2));
        if (pick(3) == 0)
            n += (size_t)snprintf(text + n, cap - n, "%s.step = %.17g\n", p, config_number(1e38));
    }
    if (pick(2))
        n += (size_t)snprintf(text + n, cap - n, "preset.1 = -1e38 0 0 0 0, 1e38 1 1 1 1\n");
    snprintf(text + n, cap - n, "button.0 = preset_next\nbutton.1 = reset\n");
}

static void random_scene(vl_scene *s)
{
    vl_scene_defaults(s);
    vl_scene_transfer *t = &s->transfer;
    t->n_points = pick(4);
    double v = pick(2) ? -1e38 : uniform(-1000, 1000);
    for (int i = 0; i < t->n_points; i++) {
        t->points[i] = (vl_tf_point){v, uniform(0, 1), uniform(0, 1), uniform(0, 1), uniform(0, 1)};
        v = pick(2) ? fmin(1e38, v + uniform(0, 1e3)) : 1e38;
    }
    s->camera.azimuth_deg = pick(2) ? uniform(-1e6, 1e6) : 0;
    s->camera.elevation_deg = pick(2) ? uniform(-1e6, 1e6) : 0;
}

/* The parameter against its resolved limits: finite, inside, the preset an index. */
static int check_params(const vl_knob_map *m, int trial, int step)
{
    const vl_knob_params *p = &m->p;
    double v[7] = {p->opacity_scale, p->window_centre, p->window_width, p->threshold,
                   p->preset,        p->azimuth_deg,   p->elevation_deg};
    for (int i = 0; i < VL_PARAM_COUNT; i++) {
        const vl_knob_limit *l = &m->lim[i];
        int bad = !isfinite(v[i]) || v[i] < l->min || v[i] > l->max;
        if (i == VL_PARAM_PRESET)
            bad = p->preset < 0 || p->preset >= (m->cfg.n_presets > 0 ? m->cfg.n_presets : 1);
        if (bad) {
            fprintf(stderr, "trial %d, event %d: %s = %g outside %g..%g\n", trial, step, params[i],
                    v[i], l->min, l->max);
            failures++;
            return -1;
        }
    }
    return 0;
}

int main(void)
{
    static char text[8192], err[512];
    static vl_knob_config cfg;
    static vl_knob_map map;
    int parsed = 0, refused = 0;
    for (int trial = 0; trial < 300; trial++) {
        random_config(text, sizeof text);
        vl_knob_config_defaults(&cfg);
        if (vl_knob_config_parse(&cfg, text, strlen(text), "k.conf", err, sizeof err)) {
            refused++;
            if (!err[0] || strchr(err, '\n')) {
                fprintf(stderr, "trial %d: refusal without one line: '%s'\n", trial, err);
                failures++;
            }
            continue;
        }
        parsed++;
        vl_scene scene;
        random_scene(&scene);
        vl_knob_map_init(&map, &cfg, &scene);
        uint64_t t_us = 1;
        for (int e = 0; e < 200; e++) {
            vl_knob_event ev = {t_us, extreme_delta(), (uint16_t)pick(5), 0, VL_KNOB_TURN};
            if (pick(8) == 0) {
                ev.kind = VL_KNOB_PRESS;
                ev.delta = 0;
                ev.knob = (uint16_t)pick(2);
            }
            t_us += pick(3) ? (uint64_t)pick(50000) : 0; /* bursts at one timestamp */
            vl_knob_map_feed(&map, &ev);
            if (check_params(&map, trial, e))
                break;
        }
        vl_scene out = scene;
        vl_knob_map_scene(&map, &out);
        vl_err why;
        if (vl_scene_check_values(&out, "knobs", &why)) {
            fprintf(stderr, "trial %d: the mapped scene is refused: %s\n", trial, why.msg);
            failures++;
        }
    }
    printf("%d mappings: %d parsed, %d refused, %d failure(s)\n", parsed + refused, parsed, refused,
           failures);
    if (parsed < 50 || refused < 10) { /* a generator stuck on one side tests nothing */
        fprintf(stderr, "the generator is off\n");
        failures++;
    }
    return failures ? 1 : 0;
}
