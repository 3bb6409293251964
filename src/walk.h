/* Internal: moving along a ray in fixed point, and over the runs of samples that empty
 * bricks let it skip (the brick skip distances come from skip.c). */
#ifndef VL_WALK_H
#define VL_WALK_H

#include "raycast.h"

#ifndef ALWAYS_INLINE
#define ALWAYS_INLINE static inline __attribute__((always_inline))
#endif

/* The brick's skip distance at p: 0 if a sample there can be visible (see vl_loop_ctx). */
ALWAYS_INLINE uint32_t brick_skip(const vl_loop_ctx *ctx, const int64_t p[3])
{
    size_t b = (size_t)(p[0] >> (32 + VL_BRICK_SHIFT)) +
               (size_t)(p[1] >> (32 + VL_BRICK_SHIFT)) * ctx->brick_stride_y +
               (size_t)(p[2] >> (32 + VL_BRICK_SHIFT)) * ctx->brick_stride_z;
    return ctx->brick_skip[b];
}

/*
 * Runs of samples inside a box of bricks. For a ray, `flip` turns a position's offset in
 * its brick into the distance to the brick's far face along the ray on each axis
 * (all ones where the ray goes up, 0 where it goes down), and run_r is 2^48 / |step| per
 * axis, rounded down. From p on, the samples within the bricks up to e - 1 away from
 * p's brick are at least min over axes of (distance / |step|) + 1 of them: each
 * quotient is found by one multiply, never too large. An empty run may therefore be
 * skipped at once (those samples change nothing, whatever jumps they are skipped in);
 * back to front, a visible run is sampled without looking at the bricks again.
 */
#define BRICK_BITS (32 + VL_BRICK_SHIFT)
#define BRICK_OFFSET_MASK (((int64_t)1 << BRICK_BITS) - 1)

typedef struct {
    int64_t flip[3];
    uint64_t r[3];
} run_axes;

ALWAYS_INLINE run_axes run_setup(const vl_ray_fx *ray, const int64_t d[3])
{
    run_axes ra;
    for (int a = 0; a < 3; a++) {
        ra.flip[a] = d[a] > 0 ? BRICK_OFFSET_MASK : 0;
        ra.r[a] = ray->run_r[a];
    }
    return ra;
}

ALWAYS_INLINE uint32_t run_length(const int64_t p[3], const run_axes *ra, uint32_t e, uint32_t left)
{
    /* e <= 255 bricks: the distance is below 2^43, and 2^27 * 2^32 fits */
    uint64_t extra = (uint64_t)(e - 1) << BRICK_BITS, k = UINT64_MAX;
    for (int a = 0; a < 3; a++) {
        uint64_t dist = (uint64_t)((p[a] & BRICK_OFFSET_MASK) ^ ra->flip[a]) + extra;
        uint64_t ka = ((dist >> 16) * ra->r[a]) >> 32;
        k = ka < k ? ka : k;
    }
    return k < left ? (uint32_t)k + 1 : left;
}

ALWAYS_INLINE void jump(int64_t p[3], const int64_t d[3], uint32_t k)
{
    p[0] += (int64_t)k * d[0];
    p[1] += (int64_t)k * d[1];
    p[2] += (int64_t)k * d[2];
}

ALWAYS_INLINE void advance(int64_t p[3], const int64_t d[3])
{
    p[0] += d[0];
    p[1] += d[1];
    p[2] += d[2];
}

ALWAYS_INLINE void retreat(int64_t p[3], const int64_t d[3])
{
    p[0] -= d[0];
    p[1] -= d[1];
    p[2] -= d[2];
}

/* Whether a ray has the partial segment e (0 front, 1 back) and it can be visible: one
 * lying in an invisible brick changes nothing, like any sample there. */
ALWAYS_INLINE int end_visible(const vl_loop_ctx *ctx, const vl_ray_fx *ray, int e)
{
    return ray->end_len_q16[e] && !brick_skip(ctx, ray->end_pos_q32[e]);
}

#endif
