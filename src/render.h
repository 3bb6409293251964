/* The renderer: one frame = prepare once, then render tiles (any order, any thread). */
#ifndef VL_RENDER_H
#define VL_RENDER_H

#include <stdint.h>
#include <stddef.h>
#include "scene.h"
#include "volume.h"

typedef struct {
    uint32_t x, y, width, height; /* pixels; y = 0 is the top row */
} vl_area;

typedef struct vl_renderer vl_renderer;

/* Allocates everything a frame needs, for images up to max_width x max_height. */
int vl_renderer_create(vl_renderer **out, const vl_volume *vol, uint32_t max_width,
                       uint32_t max_height);
void vl_renderer_destroy(vl_renderer *r);
/* How many threads will render tiles at once (default 4; more than that wait for each
 * other's working memory): sizes the per-thread working memory. Not during a frame.
 * 0, VL_ERR_ARG (0 or over 1024 threads) or VL_ERR_NOMEM (the memory as it was). */
int vl_renderer_set_workers(vl_renderer *r, uint32_t threads);

/* Per frame: camera, tables (rebuilt only if the transfer function or step changed),
 * tile grid and the specialised sample loop. No allocation. */
int vl_renderer_prepare(vl_renderer *r, const vl_scene *s);

/* What changed in the scene since the renderer's last prepare, for
 * vl_renderer_prepare_changed: the transfer function (the tables, brick skipping, the
 * light volume), the camera (the ray set-up, the cover, the light's direction), the
 * volume's slices (brick skipping, the normal field, the light volume), or anything else
 * (the render settings, effects, volume rescale: every stage). The cover is redone for
 * any change. */
#define VL_CHANGED_TRANSFER 1u
#define VL_CHANGED_CAMERA 2u
#define VL_CHANGED_SLICES 4u
#define VL_CHANGED_RENDER 8u
#define VL_CHANGED_ALL 15u
/* vl_renderer_prepare told what changed (VL_CHANGED_* bits; 0: nothing, the frame stays
 * as prepared), so that it redoes only the stages that depend on it. The first prepare,
 * and the one after a failed prepare, redo everything whatever the bits. A part that
 * changed but is not named gives a wrong frame: when in doubt, VL_CHANGED_ALL (which is
 * what vl_renderer_prepare passes). VL_ERR_ARG for bits outside VL_CHANGED_ALL. */
int vl_renderer_prepare_changed(vl_renderer *r, const vl_scene *s, unsigned changed);

/* Why the core refuses the scene's effects settings (one line naming the key), or NULL
 * when it takes them. vl_renderer_prepare returns VL_ERR_UNSUPPORTED for such a scene. */
const char *vl_renderer_refusal(const vl_scene *s);

/* What the last vl_renderer_prepare chose and did: the sample loop, the backend, and the
 * slices whose normals (gradient pass) and light (light pass) it recomputed. */
typedef struct {
    const char *loop, *backend;
    uint32_t gradient_slices, light_slices;
    uint32_t light_cells[3];
} vl_renderer_plan;
vl_renderer_plan vl_renderer_get_plan(const vl_renderer *r);

uint32_t vl_renderer_tile_count(const vl_renderer *r);
vl_area vl_renderer_tile_area(const vl_renderer *r, uint32_t tile);

/* Renders tile i into its accumulators. Thread-safe for distinct tiles.
 * Returns the number of samples taken. */
uint64_t vl_renderer_render_tile(vl_renderer *r, uint32_t tile);

/* Converts tile i to a display format (row stride in bytes), with ordered dithering
 * if the scene asks for it. Dithering uses image coordinates, so tiles agree. */
void vl_renderer_tile_pixels(const vl_renderer *r, uint32_t tile, vl_format format, void *out,
                             size_t stride);
/* The whole image in a display format, rows top to bottom. */
void vl_renderer_read_pixels(const vl_renderer *r, vl_format format, void *out, size_t stride);
/* Linear RGB floats, width*height*3, rows top to bottom, not clamped or quantised. */
void vl_renderer_read_float(const vl_renderer *r, float *rgb);

size_t vl_format_bytes_per_pixel(vl_format f);
/* n pixels of a display format as 8-bit channels, as image files hold them: one channel
 * for grey8, RGB for the others (rgb565 shown at its 5/6/5-bit levels). */
void vl_pixels_to_u8(const void *pixels, vl_format f, size_t n, uint8_t *out);

/* The bytes the renderer holds (accumulators, tables, skipping, cover, the working sets
 * of its threads), the volume not counted. */
size_t vl_renderer_working_bytes(const vl_renderer *r);

/* Nominal sample count of the prepared frame: every sample every ray would take
 * without early termination (for samples-per-second figures). */
uint64_t vl_renderer_nominal_samples(const vl_renderer *r);

#endif
