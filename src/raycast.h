/* Internal: one ray in fixed point, and the specialised loops that composite rays. */
#ifndef VL_RAYCAST_H
#define VL_RAYCAST_H

#include <stdbool.h>
#include <stdint.h>
#include "scene.h"
#include "effects.h"
#include "tf.h"
#include "volume.h"

/*
 * A ray's samples sit at t = (k + jitter) * step from the camera's reference (eye or
 * centre plane). Interior samples own a full step; the pieces of the ray before the first
 * and after the last interior segment are partial segments, sampled at their own
 * midpoints and given their true length. Pre-integrated loops sample the interior
 * segments' ends instead (n + 1 samples, half a step before and after each centre).
 */
typedef struct {
    int64_t pos_q32[3];        /* front-most interior sample, padded voxel-index coordinates */
    int64_t step_q32[3];       /* one step away from the eye */
    uint32_t n;                /* interior samples */
    int64_t k0;                /* shell index of the first interior sample */
    int64_t end_pos_q32[2][3]; /* midpoints of the partial segments: [0] front, [1] back */
    uint32_t end_len_q16[2];   /* their lengths in voxels; 0 = none */
    uint32_t run_r[3];         /* at most 2^48 / |step_q32[a]| (2^32 - 1 at most): how many
                                 * steps fit in a distance, found by a multiply */
} vl_ray_fx;

typedef struct {
    uint32_t c_q30[3]; /* accumulated colour */
    uint32_t t_q30;    /* transmittance left */
} vl_accum;

/* Samples taken at a time in a visible brick (whether they stay in it or not: an
 * invisible sample changes nothing). Sixteen rather than eight: two independent chains
 * of loads and multiplies per call keep the core busier (measured 10-25 % faster on
 * dense data with one ray sampled at a time; with a group's samples taken first, eight
 * is as fast for the ray caster but the shells algorithm then takes twice the passes,
 * 15 % slower; 32 is slower for both). */
#define VL_CHUNK 16

/* The offsets j * step of a chunk's samples, for a direction shared by many rays. */
typedef struct {
    int64_t d[3];
    uint32_t jd_lo[3][VL_CHUNK]; /* the low 32 bits of j * d[a], j < VL_CHUNK */
    uint32_t jd_at[VL_CHUNK];    /* their high 32 bits as a voxel offset, modulo 2^32 */
    int valid;
} vl_chunk_steps;

/* The table for steps d in a volume whose voxels have strides 1, stride_y, stride_z. */
void vl_chunk_steps_set(vl_chunk_steps *c, const int64_t d[3], size_t stride_y, size_t stride_z);

/* VL_CHUNK interior samples at p + j d, j = 0 .. VL_CHUNK - 1, into out, and the largest
 * of each eight into top. steps holds the offsets j d of an orthographic view's shared
 * direction (use them when steps->valid and steps->d is d, else compute them). Samples
 * past the end of the ray are taken too (never composited): they must still read inside
 * the volume, which clamping the voxel index to v->last_corner ensures. A backend's
 * operation (backend.h). */
typedef void vl_sample_chunk_fn(const vl_voxels *v, const int64_t p[3], const int64_t d[3],
                                const vl_chunk_steps *steps, uint32_t out[VL_CHUNK],
                                uint32_t top[VL_CHUNK / 8]);

typedef struct {
    vl_voxels vox;
    vl_chunk_steps steps; /* an orthographic view's direction (else not valid) */
    const vl_tf_table *tf;
    const vl_tf_step_entry *preint; /* VL_PREINT_SIZE^2, when pre-integrating */
    const uint8_t *brick_skip;      /* per brick: 0 where a sample inside can be visible;
                                     * d > 0 where no sample within d - 1 bricks can be */
    size_t brick_stride_y, brick_stride_z;
    uint32_t t_stop_q30;          /* front-to-back stops once transmittance is at or below this */
    uint32_t invisible_below_q16; /* values below this are invisible (0 when not skipping) */
    uint32_t background_q30[3];
    vl_sample_chunk_fn *chunk[2]; /* the backend's chunk sampler: [0] the rows (bytes or
                                   * 16 bits, as the volume has them), [1] z-pairs */
    const vl_effects_frame *fx;   /* the effect compositors' constants */
} vl_loop_ctx;

/* Where the shells compositor keeps a pixel between shells. */
typedef struct {
    int64_t p_q32[3];
    int64_t k;        /* the shell of the next interior sample */
    uint32_t next;    /* the next pixel waiting for the same pass */
    uint32_t left;    /* interior samples still to take */
    uint32_t front;   /* pre-integration: the value at the segment's front */
    uint32_t t, c[3]; /* in the preset's format */
} vl_shell_pixel;

/* Composites one ray into acc (background included). Returns the samples taken. */
typedef uint32_t (*vl_ray_loop)(const vl_loop_ctx *ctx, const vl_ray_fx *ray, vl_accum *acc);
/* Composites n rays shell by shell (same samples, same order per pixel, so the same
 * bits as the ray loop); st is scratch for n pixels. Returns the samples taken. */
typedef uint64_t (*vl_shell_loop)(const vl_loop_ctx *ctx, const vl_ray_fx *rays, uint32_t n,
                                  vl_shell_pixel *st, vl_accum *acc);

typedef enum {
    VL_SAMPLE_TRILINEAR,
    VL_SAMPLE_TRILINEAR_Q8,
    VL_SAMPLE_NEAREST,
    VL_SAMPLER_COUNT
} vl_sampler;
typedef enum {
    VL_COMPOSITE_Q30,
    VL_COMPOSITE_Q15,
    VL_COMPOSITE_Q15_FAST,
    VL_COMPOSITE_PREINT,
    /* the effects (composite.h), Q30 like VL_COMPOSITE_Q30: gradient shading (with the
     * opacity scaled by the gradient magnitude: _GOP), single scattering, both */
    VL_COMPOSITE_SHADED,
    VL_COMPOSITE_SHADED_GOP,
    VL_COMPOSITE_SCATTER,
    VL_COMPOSITE_SHADED_SCATTER,
    VL_COMPOSITE_SHADED_GOP_SCATTER
} vl_compositor;

/* A kind of sample loop: one entry of the list in loop_kinds.h. */
typedef struct {
    vl_sampler sampler;
    vl_compositor compositor;
    vl_order order;
    bool chunked; /* the backend samples a chunk at a time (vl_loop_ctx.chunk) */
    bool grey;    /* the table's three colour channels are equal everywhere */
} vl_loop_kind;

/* Composites VL_GROUP rays at once, each as the ray loop would (the same bits), ray *rays[k]
 * into *acc[k]. */
#define VL_GROUP 4
typedef uint32_t (*vl_ray_group_loop)(const vl_loop_ctx *ctx, const vl_ray_fx *const *rays,
                                      vl_accum *const *acc);

/* A kind's loops: the ray loop always; the group and shells loops where it has them
 * (else NULL). */
typedef struct {
    vl_loop_kind kind;
    vl_ray_loop ray;
    vl_ray_group_loop group;
    vl_shell_loop shells;
    const char *name; /* the kind's name: order, variant, sampler, compositor */
} vl_loops;

/* The loops of kind k; NULL for a kind the list does not have. */
const vl_loops *vl_loops_find(vl_loop_kind k);

#endif
