/* Internal: one ray in fixed point, and the specialised sample loops that composite it. */
#ifndef VL_RAYCAST_H
#define VL_RAYCAST_H

#include <stdint.h>
#include "tf.h"
#include "volume.h"

/*
 * A ray's samples sit at t = k * step from the camera's reference (eye or centre plane).
 * Interior samples own a full step; the pieces of the ray before the first and after the
 * last interior segment are partial segments, sampled at their own midpoints and given
 * their true length.
 */
typedef struct {
    int64_t pos_q32[3];         /* front-most interior sample, padded voxel-index coordinates */
    int64_t step_q32[3];        /* one step away from the eye */
    uint32_t n;                 /* interior samples */
    int64_t end_pos_q32[2][3];  /* midpoints of the partial segments: [0] front, [1] back */
    uint32_t end_len_q16[2];    /* their lengths in voxels; 0 = none */
} vl_ray_fx;

typedef struct {
    uint32_t c_q30[3];          /* accumulated colour */
    uint32_t t_q30;             /* transmittance left */
} vl_accum;

typedef struct {
    vl_voxels vox;
    const vl_tf_table *tf;
    uint32_t t_stop_q30;        /* front-to-back stops once transmittance is at or below this */
    uint32_t background_q30[3];
} vl_loop_ctx;

/* Composites one ray into acc (background included). Returns the samples taken. */
typedef uint32_t (*vl_ray_loop)(const vl_loop_ctx *ctx, const vl_ray_fx *ray, vl_accum *acc);

typedef enum { VL_LOOP_FTB_TRILINEAR, VL_LOOP_FTB_NEAREST, VL_LOOP_BTF_TRILINEAR,
               VL_LOOP_BTF_NEAREST, VL_LOOP_COUNT } vl_loop_kind;

vl_ray_loop vl_raycast_loop(vl_loop_kind kind);

#endif
