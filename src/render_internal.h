/* Internal: what the renderer's files share beyond the public interface. */
#ifndef VL_RENDER_INTERNAL_H
#define VL_RENDER_INTERNAL_H

#include "render.h"
#include "raycast.h"

/* The accumulator of image pixel (x, y) of the prepared frame. */
const vl_accum *vl_renderer_pixel(const vl_renderer *r, uint32_t x, uint32_t y);
/* Whether the prepared frame dithers its output. */
int vl_renderer_dither(const vl_renderer *r);
/* Pixel (x, y)'s ray as the plain C set-up makes it (0 if it misses the box; cut to the
 * cover's depths, as the frame's set-ups cut it), and the rays of pixels x .. x + 3 of
 * row y as the frame's four-at-once set-up makes them (a bit per ray that hits; -1
 * where the frame or the CPU has none). For tests: both must agree. */
int vl_renderer_setup_plain(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *ray);
int vl_renderer_setup_quad(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *const ray[4]);
/* The same for pixels x .. x + 7 as the eight-at-once set-up (AVX-512) makes them. */
int vl_renderer_setup_eight(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *const ray[8]);
/* Pixel (x, y)'s ray with all its interior samples, before the cover cuts those it says
 * are invisible; whether the cover lets the pixel cast a ray at all; and whether the
 * brick of padded voxel-index position p can hold a visible sample. For tests: every
 * sample cut must lie in an invisible brick. */
int vl_renderer_setup_whole(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *ray);
int vl_renderer_covered(const vl_renderer *r, uint32_t x, uint32_t y);
/* Fills every tile's part of the cover, as rendering the tiles would (before the two
 * above and the set-ups are asked about a prepared frame's rays). */
void vl_renderer_cover_tiles(vl_renderer *r);
int vl_renderer_brick_visible(const vl_renderer *r, const int64_t p_q32[3]);

#endif
