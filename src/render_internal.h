/* Internal: what the renderer's files share beyond the public interface. */
#ifndef VL_RENDER_INTERNAL_H
#define VL_RENDER_INTERNAL_H

#include "render.h"
#include "raycast.h"

/* The accumulator of image pixel (x, y) of the prepared frame. */
const vl_accum *vl_renderer_pixel(const vl_renderer *r, uint32_t x, uint32_t y);
/* Whether the prepared frame dithers its output. */
int vl_renderer_dither(const vl_renderer *r);

#endif
