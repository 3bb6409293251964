/* libFuzzer target: a knob mapping file, then knob events, through the mapping. The input
 * is the file's text up to the first NUL, then 8-byte events (knob, kind, a 32-bit delta,
 * a 16-bit gap in ms). Whatever they hold, every parameter stays finite and in its range
 * and the mapped scene is one the renderers accept; otherwise abort. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "knob.h"
#include "vl_error.h"
#include "vl_io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static vl_knob_config cfg;
static vl_knob_map map;

static void check(const vl_knob_map *m)
{
    const vl_knob_params *p = &m->p;
    double v[VL_PARAM_COUNT] = {p->opacity_scale, p->window_centre, p->window_width, p->threshold,
                                p->preset,        p->azimuth_deg,   p->elevation_deg};
    for (int i = 0; i < VL_PARAM_COUNT; i++)
        if (i != VL_PARAM_PRESET &&
            (!isfinite(v[i]) || v[i] < m->lim[i].min || v[i] > m->lim[i].max))
            abort();
    if (p->preset < 0 || (m->cfg.n_presets > 0 && p->preset >= m->cfg.n_presets))
        abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[256];
    const uint8_t *nul = memchr(data, 0, size);
    size_t text_len = nul ? (size_t)(nul - data) : size;
    vl_knob_config_defaults(&cfg);
    if (vl_knob_config_parse(&cfg, (const char *)data, text_len, "fuzz", err, sizeof err)) {
        if (!memchr(err, '\0', sizeof err) || strchr(err, '\n'))
            abort();
        return 0;
    }
    vl_scene scene;
    vl_scene_defaults(&scene);
    scene.transfer.n_points = 2;
    scene.transfer.points[0] = (vl_tf_point){0, 0, 0, 0, 0};
    scene.transfer.points[1] = (vl_tf_point){255, 1, 1, 1, 1};
    vl_knob_map_init(&map, &cfg, &scene);
    check(&map);
    uint64_t t_us = 1;
    for (const uint8_t *e = nul ? nul + 1 : data + size; e + 8 <= data + size; e += 8) {
        int32_t delta;
        memcpy(&delta, e + 2, sizeof delta);
        vl_knob_event ev = {t_us, delta, e[0], (uint8_t)(e[1] >> 2), (vl_knob_kind)(e[1] % 3)};
        if (ev.kind != VL_KNOB_TURN)
            ev.delta = 0;
        t_us += (uint64_t)(e[6] | e[7] << 8) * 1000;
        vl_knob_map_feed(&map, &ev);
        check(&map);
    }
    vl_scene out = scene;
    vl_knob_map_scene(&map, &out);
    if (vl_scene_check_values(&out, "fuzz", NULL) != VL_OK)
        abort();
    return 0;
}
