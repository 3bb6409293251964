/* What the core tests share: a frame rendered whole, and rays compared field by field. */
#ifndef VL_CORE_CHECK_H
#define VL_CORE_CHECK_H

#include "render.h"
#include "raycast.h"
#include "vl_test.h"

/* Prepares scene s and renders every tile, one after the other, into out (RGB floats);
 * returns the samples taken. */
static inline uint64_t render_frame(vl_renderer *r, const vl_scene *s, float *out)
{
    uint64_t samples = 0;
    CHECK(vl_renderer_prepare(r, s) == 0);
    for (uint32_t t = 0; t < vl_renderer_tile_count(r); t++)
        samples += vl_renderer_render_tile(r, t);
    vl_renderer_read_float(r, out);
    return samples;
}

/* Whether two rays are the same in every field a loop reads. */
static inline int same_ray(const vl_ray_fx *a, const vl_ray_fx *b)
{
    int same = a->n == b->n && a->k0 == b->k0;
    for (int e = 0; e < 2; e++) {
        same &= a->end_len_q16[e] == b->end_len_q16[e];
        for (int i = 0; i < 3; i++)
            same &= a->end_pos_q32[e][i] == b->end_pos_q32[e][i];
    }
    for (int i = 0; i < 3; i++)
        same &= a->pos_q32[i] == b->pos_q32[i] && a->step_q32[i] == b->step_q32[i] &&
                a->run_r[i] == b->run_r[i];
    return same;
}

#endif
