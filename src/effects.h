/* Internal: the per-sample effects' frame constants and their volumes (gradient shading,
 * single scattering), as the effect compositors of composite.h read them. */
#ifndef VL_EFFECTS_H
#define VL_EFFECTS_H

#include <stddef.h>
#include <stdint.h>
#include "scene.h"
#include "tf.h"
#include "volume.h"

/*
 * The normal field: one 32-bit word per padded voxel, laid out like the voxels (the same
 * strides): bytes 0..2 the outward unit normal -grad v / |grad v| in Q7 (int8, 127 = 1),
 * quantised to gradient_bits; byte 3 the gradient magnitude, min(255, |grad v| * 255 /
 * VL_GRADIENT_FULL_Q16) with grad v in q16 units per voxel length. Where |grad v| is below
 * VL_GRADIENT_MIN_Q16 the normal is 0 (diffuse and specular vanish, ambient stays). The
 * padding layer holds 0.
 */
#define VL_GRADIENT_MIN_Q16 128   /* 1/512 of the value range per voxel */
#define VL_GRADIENT_FULL_Q16 8192 /* gradient opacity reaches 1 at 1/8 of the range per voxel */

typedef struct {
    uint32_t *normal;     /* padded voxels */
    uint64_t *generation; /* per slice: the volume's generation the field was built from */
    size_t words;
    uint32_t dims[3];
    uint32_t bits;         /* gradient_bits the field was built with (0: never built) */
    double inv_spacing[3]; /* smallest spacing / spacing[a] */
} vl_gradient;

int vl_gradient_init(vl_gradient *g, const vl_volume *vol);
void vl_gradient_free(vl_gradient *g);
/* Recomputes the normals of unpadded slices z0 .. z1 (inclusive, clamped to the volume). */
void vl_gradient_update_slab(vl_gradient *g, const vl_voxels *v, uint32_t z0, uint32_t z1);
/* Brings the field up to date with the volume: the slab around each slice written since
 * the last call (all of it when gradient_bits changed). Returns the slices recomputed. */
uint32_t vl_gradient_sync(vl_gradient *g, const vl_volume *vol, uint32_t bits);

/* The specular table: index = max(0, n.h) in Q12 (VL_SHADE_ENTRIES - 1 = 1). */
#define VL_SHADE_BITS 12
#define VL_SHADE_ENTRIES ((1u << VL_SHADE_BITS) + 1)

/* The renormalisation of an interpolated gradient g (integer components): |g|^2 shifted
 * left by an even 2k into [2^30, 2^32), then entry (|g|^2 2^2k >> 22) - 256 holds
 * ceil(2^31 32512 / sqrt of the lower end of its range), so that g entry 2^k >> 31 has
 * a length from 32512 (127 * 256, the Q7 unit times 256) to 32512 (1 + 2^-9): never
 * shorter, so that a normal along the light or the half vector still gives a cosine of
 * exactly 1 (clamped), as a unit normal word does. */
#define VL_RENORM_ENTRIES 768

/*
 * The light volume: transmittance from the light to the centre of each cell of
 * light_grid^3 voxels, Q15 (32768 = 1) in a uint16 per cell, x fastest.
 */
typedef struct {
    uint16_t *t_q15;
    size_t cells, capacity;
    uint32_t n[3];  /* cells per axis */
    uint32_t shift; /* log2 light_grid */
    uint64_t *generation;
    int valid;
    double light[3]; /* the direction of travel (volume frame) it was built for */
    uint32_t alpha_full_q30[VL_TF_ENTRIES], alpha_half_q30[VL_TF_ENTRIES];
} vl_light;

int vl_light_init(vl_light *l, const vl_volume *vol);
void vl_light_free(vl_light *l);
/* Makes room for light_grid (1, 2 or 4) cells: allocates when the grid gets finer than
 * any before (the first time scattering is switched on). 0 or VL_ERR_NOMEM/VL_ERR_ARG. */
int vl_light_reserve(vl_light *l, const vl_volume *vol, uint32_t grid);
/* Recomputes the cells whose light can cross unpadded slices z0 .. z1 and beyond, for the
 * light travelling along dir (volume frame, physical; unit), the extinctions of tf. */
void vl_light_update(vl_light *l, const vl_voxels *v, const double spacing[3], double vox_len,
                     const vl_tf_table *tf, const double dir[3], uint32_t z0, uint32_t z1);
/* Brings the light volume up to date: whole when rebuild, else downstream of each
 * slice written since. Returns the slices whose light was recomputed. */
uint32_t vl_light_sync(vl_light *l, const vl_volume *vol, double vox_len, const vl_tf_table *tf,
                       const double dir[3], int rebuild);

/* What the effect compositors read per frame. */
typedef struct {
    const uint32_t *normal;
    int32_t l_q20[3], h_q20[3]; /* towards the light, half vector, scaled so that their dot
                                 * product with a Q7 normal is the cosine in Q20 */
    uint32_t ambient_q30, diffuse_q30;
    uint32_t specular_q30[VL_SHADE_ENTRIES]; /* ks * x^shininess, x = i / 4096 */
    uint32_t gop_q30[256];                   /* gradient opacity factor per magnitude byte */
    uint32_t renorm[VL_RENORM_ENTRIES];      /* see VL_RENORM_ENTRIES */
    const uint16_t *light_q15;
    uint32_t light_shift, light_max[3];
    size_t light_stride_y, light_stride_z;
    uint32_t scatter_q30[3]; /* albedo * p(cos theta) * E per channel (orthographic) */
} vl_effects_frame;

/* The shading constants of a frame from the scene's effects and the camera's basis. */
void vl_effects_shade_setup(vl_effects_frame *f, const vl_scene_effects *e, const double right[3],
                            const double up[3], const double forward[3]);
/* The light's direction of travel in the volume frame (unit; 0 0 0 if none given). */
void vl_effects_light_dir(const vl_scene_effects *e, const double right[3], const double up[3],
                          const double forward[3], double dir[3]);
/* Henyey-Greenstein phase, normalised to 1 over the sphere. */
double vl_phase_hg(double g, double cos_theta);

#endif
