/* The sample loops: integer only (built with -mgeneral-regs-only for aarch64 to prove it).
 * Each loop is one generic function specialised at compile time by constant arguments,
 * so the per-sample path has no branch on a scene option. */
#include <string.h>
#include "raycast.h"
#include "loop_kinds.h"
#include "precision.h"
#include "vl_fixed.h"

#define ALWAYS_INLINE static inline __attribute__((always_inline))

/* ---- sampling ---------------------------------------------------------------------- */

ALWAYS_INLINE int32_t lerp_q8(int32_t a, int32_t b, int32_t w_q8)
{
    return a + (((b - a) * w_q8 + 128) >> 8);
}

/* The trilinear value at p from its eight voxels: row r of c0 at z, of c1 at z + 1, with
 * the rows (x, y), (x + 1, y), (x, y + 1), (x + 1, y + 1). */
ALWAYS_INLINE uint32_t trilinear(const int32_t c0[4], const int32_t c1[4], const int64_t p[3],
                                 vl_sampler s)
{
    if (s == VL_SAMPLE_TRILINEAR_Q8) {
        int32_t wx = (int32_t)((uint64_t)p[0] >> 24) & 0xff;
        int32_t wy = (int32_t)((uint64_t)p[1] >> 24) & 0xff;
        int32_t wz = (int32_t)((uint64_t)p[2] >> 24) & 0xff;
        int32_t a0 = lerp_q8(c0[0], c0[1], wx), a1 = lerp_q8(c0[2], c0[3], wx);
        int32_t b0 = lerp_q8(c1[0], c1[1], wx), b1 = lerp_q8(c1[2], c1[3], wx);
        return (uint32_t)lerp_q8(lerp_q8(a0, a1, wy), lerp_q8(b0, b1, wy), wz);
    }
    int32_t wx = (int32_t)((uint64_t)p[0] >> VL_WEIGHT_SHIFT) & 0x7fff;
    int32_t wy = (int32_t)((uint64_t)p[1] >> VL_WEIGHT_SHIFT) & 0x7fff;
    int32_t wz = (int32_t)((uint64_t)p[2] >> VL_WEIGHT_SHIFT) & 0x7fff;
    int32_t a0 = vl_lerp_q15(c0[0], c0[1], wx), a1 = vl_lerp_q15(c0[2], c0[3], wx);
    int32_t b0 = vl_lerp_q15(c1[0], c1[1], wx), b1 = vl_lerp_q15(c1[2], c1[3], wx);
    return (uint32_t)vl_lerp_q15(vl_lerp_q15(a0, a1, wy), vl_lerp_q15(b0, b1, wy), wz);
}

ALWAYS_INLINE uint32_t sample(const vl_voxels *v, const int64_t p[3], vl_sampler s)
{
    if (s == VL_SAMPLE_NEAREST) {
        size_t ix = (size_t)((p[0] + VL_ROUND_NEAREST_Q32) >> 32);
        size_t iy = (size_t)((p[1] + VL_ROUND_NEAREST_Q32) >> 32);
        size_t iz = (size_t)((p[2] + VL_ROUND_NEAREST_Q32) >> 32);
        return v->q16[ix + iy * v->stride_y + iz * v->stride_z];
    }
    size_t ix = (size_t)(p[0] >> 32), iy = (size_t)(p[1] >> 32), iz = (size_t)(p[2] >> 32);
    const uint16_t *a = v->q16 + ix + iy * v->stride_y + iz * v->stride_z;
    const uint16_t *b = a + v->stride_z;
    size_t sy = v->stride_y;
    const int32_t c0[4] = {a[0], a[1], a[sy], a[sy + 1]}, c1[4] = {b[0], b[1], b[sy], b[sy + 1]};
    return trilinear(c0, c1, p, s);
}

/*
 * Whether a ray with step d reads the z-pairs (where there are any) rather than the 16-bit
 * rows: measured faster unless the ray runs mostly along x, where the gathers' lanes fall
 * close together and were up to half as slow again (sparse sampling at elevation 0: 87
 * against 104 ms at azimuth 0, 121 against 81 at 90, crossing near 37 degrees).
 */
ALWAYS_INLINE int zpairs_suit(const int64_t d[3])
{
    int64_t ax = d[0] < 0 ? -d[0] : d[0], ay = d[1] < 0 ? -d[1] : d[1], az = d[2] < 0 ? -d[2] : d[2];
    return 4 * ax < 3 * (ay > az ? ay : az);
}

/* sample() for trilinear samplers, reading an 8-bit volume's z-pairs where it has them
 * and a ray with step d reads them (the same bytes: a q16 there is its byte times 256).
 * A partial segment's sample is then read from the lines the chunks around it read, not
 * from the 16-bit copy the SIMD sampler leaves cold: its first load was a cache miss per
 * ray, 5 % of the time. */
ALWAYS_INLINE uint32_t sample_near_chunks(const vl_voxels *v, const int64_t p[3],
                                          const int64_t d[3], vl_sampler s)
{
    if (!v->zpair || s == VL_SAMPLE_NEAREST || !zpairs_suit(d))
        return sample(v, p, s);
    size_t ix = (size_t)(p[0] >> 32), iy = (size_t)(p[1] >> 32), iz = (size_t)(p[2] >> 32);
    const uint16_t *a = v->zpair + ix + iy * v->stride_y + iz * v->stride_z, *b = a + v->stride_y;
    /* each word: the voxel's byte at z, and above it the byte at z + 1 */
    const int32_t c0[4] = {(a[0] & 0xff) << 8, (a[1] & 0xff) << 8, (b[0] & 0xff) << 8,
                           (b[1] & 0xff) << 8};
    const int32_t c1[4] = {a[0] & 0xff00, a[1] & 0xff00, b[0] & 0xff00, b[1] & 0xff00};
    return trilinear(c0, c1, p, s);
}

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

ALWAYS_INLINE uint32_t run_length(const int64_t p[3], const run_axes *ra, uint32_t e,
                                  uint32_t left)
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


/* ---- compositing, in the preset's format ---------------------------------------------- */

typedef struct {
    uint32_t t, c[3];
} state;

/* How a ray composites: back to front, and whether the table is grey (all three colour
 * channels equal everywhere: then one is computed and copied, the same bits). */
#define BTF 1
#define GREY 2

ALWAYS_INLINE uint32_t one(vl_compositor m)
{
    return m == VL_COMPOSITE_Q15 || m == VL_COMPOSITE_Q15_FAST ? VL_ONE_Q15U : VL_ONE_Q30;
}

ALWAYS_INLINE int is_q15(vl_compositor m)
{
    return m == VL_COMPOSITE_Q15 || m == VL_COMPOSITE_Q15_FAST;
}

/* Q30: front to back C += T (a c); T *= 1 - a. Back to front B = (a c) + (1 - a) B. */
ALWAYS_INLINE void blend_q30(state *s, uint32_t alpha, const uint32_t ca[3], int f)
{
    uint32_t keep = VL_ONE_Q30 - alpha;
    /* written out per channel so that the state stays in registers */
    if (f & BTF) {
        s->c[0] = vl_mul_q30(s->c[0], keep) + ca[0];
        s->c[1] = vl_mul_q30(s->c[1], keep) + ca[1];
        s->c[2] = vl_mul_q30(s->c[2], keep) + ca[2];
    } else {
        s->c[0] += vl_mul_q30(s->t, ca[0]);
        if (!(f & GREY)) {
            s->c[1] += vl_mul_q30(s->t, ca[1]);
            s->c[2] += vl_mul_q30(s->t, ca[2]);
        }
    }
    s->t = vl_mul_q30(s->t, keep);
}

/*
 * Q15, with unpremultiplied colour c. Front to back, the colour gained is the
 * transmittance lost times c, summed exactly in Q30 (Q15 x Q15): the sum can never
 * exceed 1 - T, so no rounding can saturate or wrap it. Back to front, one rounding
 * of (1 - a) B + a c, which cannot exceed 1 either.
 */
ALWAYS_INLINE void blend_q15(state *s, uint32_t alpha, const uint32_t c[3], int f)
{
    uint32_t keep = VL_ONE_Q15U - alpha;
    if (f & BTF) {
        s->c[0] = (s->c[0] * keep + c[0] * alpha + VL_ROUND_NEAREST_Q15U) >> 15;
        s->c[1] = (s->c[1] * keep + c[1] * alpha + VL_ROUND_NEAREST_Q15U) >> 15;
        s->c[2] = (s->c[2] * keep + c[2] * alpha + VL_ROUND_NEAREST_Q15U) >> 15;
        return;
    }
    uint32_t t = (s->t * keep + VL_ROUND_NEAREST_Q15U) >> 15, lost = s->t - t;
    s->c[0] += lost * c[0];
    if (!(f & GREY)) {
        s->c[1] += lost * c[1];
        s->c[2] += lost * c[2];
    }
    s->t = t;
}

/* An interior sample of value q16: one table lookup. */
ALWAYS_INLINE void interior(const vl_loop_ctx *ctx, state *s, uint32_t q16, int f,
                            vl_compositor m)
{
    const vl_tf_table *tf = ctx->tf;
    if (!is_q15(m) && (f & GREY)) {
        uint32_t i = (q16 + VL_TF_ROUND) >> VL_TF_SHIFT, ca[3] = {tf->grey_step[i].ca_q30, 0, 0};
        blend_q30(s, tf->grey_step[i].alpha_q30, ca, f);
        return;
    }
    if (!is_q15(m)) {
        const vl_tf_step_entry *e = &tf->step[(q16 + VL_TF_ROUND) >> VL_TF_SHIFT];
        blend_q30(s, e->alpha_q30, e->ca_q30, f);
        return;
    }
    const vl_tf_step16_entry *e =
        m == VL_COMPOSITE_Q15 ? &tf->step16[(q16 + VL_TF_ROUND) >> VL_TF_SHIFT]
                              : &tf->fast16[(q16 + (1u << (VL_FAST_TF_SHIFT - 1))) >> VL_FAST_TF_SHIFT];
    uint32_t c[3] = {e->c_q15[0], e->c_q15[1], e->c_q15[2]};
    blend_q15(s, e->alpha_q15, c, f);
}

/* A pre-integrated segment from value front to value back. */
ALWAYS_INLINE void segment(const vl_loop_ctx *ctx, state *s, uint32_t front, uint32_t back,
                           int btf)
{
    const vl_tf_step_entry *e =
        &ctx->preint[((front + VL_PREINT_ROUND) >> VL_PREINT_SHIFT) * VL_PREINT_SIZE +
                     ((back + VL_PREINT_ROUND) >> VL_PREINT_SHIFT)];
    blend_q30(s, e->alpha_q30, e->ca_q30, btf);
}

/* A partial segment: opacity from the extinction and the true length. */
ALWAYS_INLINE void partial(const vl_loop_ctx *ctx, state *s, uint32_t q16, uint32_t len_q16,
                           int f, vl_compositor m)
{
    const vl_tf_rho_entry *e = &ctx->tf->rho[(q16 + VL_TF_ROUND) >> VL_TF_SHIFT];
    uint32_t alpha = vl_segment_alpha_q30(e->rho_q40, len_q16), col[3] = {0, 0, 0};
    int channels = f & GREY ? 1 : 3;
    if (is_q15(m)) {
        for (int c = 0; c < channels; c++)
            col[c] = (e->c_q30[c] + VL_ROUND_NEAREST_Q15U) >> 15;
        blend_q15(s, (alpha + VL_ROUND_NEAREST_Q15U) >> 15, col, f);
        return;
    }
    for (int c = 0; c < channels; c++)
        col[c] = vl_mul_q30(e->c_q30[c], alpha);
    blend_q30(s, alpha, col, f);
}

ALWAYS_INLINE void start(const vl_loop_ctx *ctx, state *s, int f, vl_compositor m)
{
    int btf = f & BTF;
    s->t = one(m);
    for (int c = 0; c < 3; c++) {
        uint32_t bg = ctx->background_q30[c];
        s->c[c] = !btf ? 0 : one(m) == VL_ONE_Q15U ? (bg + VL_ROUND_NEAREST_Q15U) >> 15 : bg;
    }
}

/* To the framebuffer's Q30, with the background behind a front-to-back ray. Q15 front
 * to back already sums its colour in Q30. */
ALWAYS_INLINE void finish(const vl_loop_ctx *ctx, const state *s, vl_accum *acc, int f,
                          vl_compositor m)
{
    int shift = is_q15(m) ? 15 : 0, btf = f & BTF;
    acc->t_q30 = s->t << shift;
    for (int c = 0; c < 3; c++) {
        uint32_t sc = f & GREY ? s->c[0] : s->c[c];
        acc->c_q30[c] = btf ? sc << shift : sc;
        if (!btf)
            acc->c_q30[c] += vl_mul_q30(acc->t_q30, ctx->background_q30[c]);
    }
}

ALWAYS_INLINE uint32_t t_stop(const vl_loop_ctx *ctx, vl_compositor m)
{
    return one(m) == VL_ONE_Q15U ? ctx->t_stop_q30 >> 15 : ctx->t_stop_q30;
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

/* A front-to-back ray's start: empty, then its front partial segment. */
ALWAYS_INLINE void ray_front(const vl_loop_ctx *ctx, const vl_ray_fx *ray, state *s,
                             uint64_t *taken, vl_sampler sm, vl_compositor m, int g)
{
    start(ctx, s, g, m);
    if (end_visible(ctx, ray, 0)) {
        partial(ctx, s, sample_near_chunks(&ctx->vox, ray->end_pos_q32[0], ray->step_q32, sm),
                ray->end_len_q16[0], g, m);
        (*taken)++;
    }
}

/* Its end: the back partial segment unless the ray is opaque, and the colour into acc. */
ALWAYS_INLINE void ray_back(const vl_loop_ctx *ctx, const vl_ray_fx *ray, state *s,
                            vl_accum *acc, uint64_t *taken, vl_sampler sm, vl_compositor m, int g)
{
    if (end_visible(ctx, ray, 1) && s->t > t_stop(ctx, m)) {
        partial(ctx, s, sample_near_chunks(&ctx->vox, ray->end_pos_q32[1], ray->step_q32, sm),
                ray->end_len_q16[1], g, m);
        (*taken)++;
    }
    finish(ctx, s, acc, g, m);
}

/* ---- one ray at a time -------------------------------------------------------------- */

/* VL_CHUNK samples from p on, by the frame's backend (when the loop is chunked: then 1),
 * or not at all (0). The backend's sampler for the layout the ray reads: the z-pairs
 * where there are any and the direction suits them, else the 16-bit rows. */
ALWAYS_INLINE int chunk_values(const vl_loop_ctx *ctx, const int64_t p[3], const int64_t d[3],
                               int chunked, uint32_t out[VL_CHUNK], uint32_t top[VL_CHUNK / 8])
{
    if (!chunked)
        return 0;
    int zpair = ctx->vox.zpair && zpairs_suit(d);
    ctx->chunk[zpair](&ctx->vox, p, d, &ctx->steps, out, top);
    return 1;
}

/*
 * One step of a front-to-back ray at p with `left` interior samples to go (and T above
 * the stop level): a run of samples in empty bricks skipped at once, or up to VL_CHUNK
 * samples composited (by SIMD where there is a path, stopping after the sample
 * that makes the ray opaque). Returns how many samples it passed; p follows.
 * It comes in two halves, so that several rays can take their samples before any of
 * them composites (see group_ftb): step_begin jumps (returning the samples passed), or
 * takes the SIMD chunk's values into q and top (setting *sampled, returning 0), or where
 * there is no SIMD path takes the whole step; step_end composites a sampled chunk.
 */
ALWAYS_INLINE uint32_t step_begin(const vl_loop_ctx *ctx, state *s, int64_t p[3],
                                  const int64_t d[3], const run_axes *ra, uint32_t left,
                                  uint32_t stop, uint64_t *taken, vl_sampler sm,
                                  vl_compositor m, int chunked, int g, uint32_t q[VL_CHUNK],
                                  uint32_t top[VL_CHUNK / 8], int *sampled)
{
    *sampled = 0;
    uint32_t e = brick_skip(ctx, p);
    if (e) {
        uint32_t k = run_length(p, ra, e, left);
        jump(p, d, k);
        return k;
    }
    if (chunk_values(ctx, p, d, chunked, q, top)) {
        *sampled = 1;
        return 0;
    }
    uint32_t j = 0;
    for (uint32_t end = left < VL_CHUNK ? left : VL_CHUNK; j < end && s->t > stop; j++) {
        uint32_t v = sample(&ctx->vox, p, sm);
        if (v >= ctx->invisible_below_q16) /* below it, nothing to add */
            interior(ctx, s, v, g, m);
        advance(p, d);
    }
    *taken += j;
    return j;
}

ALWAYS_INLINE uint32_t step_end(const vl_loop_ctx *ctx, state *s, int64_t p[3],
                                const int64_t d[3], uint32_t left, uint32_t stop,
                                uint64_t *taken, vl_compositor m, int g,
                                const uint32_t q[VL_CHUNK], const uint32_t top[VL_CHUNK / 8])
{
    /* the ray's last chunk may be short: only its first `left` values are the ray's */
    uint32_t n = left < VL_CHUNK ? left : VL_CHUNK, j = 0;
    for (int h = 0; j < n && s->t > stop; h++) {
        /* eight values all below the first visible one add nothing (beyond n, the
         * values only make the largest larger) */
        uint32_t end = j + 8 < n ? j + 8 : n;
        if (top[h] < ctx->invisible_below_q16) {
            j = end;
            continue;
        }
        while (j < end) {
            interior(ctx, s, q[j++], g, m);
            if (s->t <= stop)
                break;
        }
    }
    jump(p, d, j);
    *taken += j;
    return j;
}

ALWAYS_INLINE uint32_t ray_step(const vl_loop_ctx *ctx, state *s, int64_t p[3],
                                const int64_t d[3], const run_axes *ra,
                                uint32_t left, uint32_t stop, uint64_t *taken, vl_sampler sm,
                                vl_compositor m, int chunked, int g)
{
    uint32_t q[VL_CHUNK], top[VL_CHUNK / 8];
    int sampled;
    uint32_t k = step_begin(ctx, s, p, d, ra, left, stop, taken, sm, m, chunked, g, q, top, &sampled);
    return sampled ? step_end(ctx, s, p, d, left, stop, taken, m, g, q, top) : k;
}

ALWAYS_INLINE uint32_t ray_ftb(const vl_loop_ctx *ctx, const vl_ray_fx *ray, vl_accum *acc,
                               vl_sampler sm, vl_compositor m, int chunked, int g)
{
    state s;
    uint64_t taken = 0;
    uint32_t stop = t_stop(ctx, m);
    ray_front(ctx, ray, &s, &taken, sm, m, g);
    int64_t p[3] = {ray->pos_q32[0], ray->pos_q32[1], ray->pos_q32[2]};
    if (m == VL_COMPOSITE_PREINT) {
        for (int a = 0; a < 3; a++)
            p[a] -= ray->step_q32[a] / 2;
        uint32_t front = ray->n ? sample(&ctx->vox, p, sm) : 0;
        for (uint32_t i = 0; i < ray->n && s.t > stop; i++) {
            advance(p, ray->step_q32);
            uint32_t back = sample(&ctx->vox, p, sm);
            segment(ctx, &s, front, back, 0);
            front = back;
            taken++;
        }
    } else {
        const int64_t *d = ray->step_q32;
        run_axes ra = run_setup(ray, d);
        for (uint32_t i = 0; i < ray->n && s.t > stop;)
            i += ray_step(ctx, &s, p, d, &ra, ray->n - i, stop, &taken, sm, m, chunked, g);
    }
    ray_back(ctx, ray, &s, acc, &taken, sm, m, g);
    return (uint32_t)taken;
}

/*
 * VL_GROUP rays at once: each takes its steps in turn with the others', every ray's
 * samples of a round before any ray's compositing, so the core has independent chains
 * of work (the interpolation's loads and multiplies; a ray's compositing waits on its
 * own transmittance, sample after sample). Each ray sees exactly ray_ftb's steps, so the
 * bits are the same. Pre-integrated segments go through ray_ftb one ray at a time.
 */
typedef struct {
    state s;
    int64_t p[3];
    uint32_t i;
    run_axes ra;
} ray_walk;

ALWAYS_INLINE uint32_t group_ftb(const vl_loop_ctx *ctx, const vl_ray_fx *const *rays,
                                 vl_accum *const *acc, vl_sampler sm, vl_compositor m, int chunked,
                                 int g)
{
    uint64_t taken = 0;
    uint32_t stop = t_stop(ctx, m);
    ray_walk w[VL_GROUP];
    for (int k = 0; k < VL_GROUP; k++) {
        ray_front(ctx, rays[k], &w[k].s, &taken, sm, m, g);
        for (int a = 0; a < 3; a++)
            w[k].p[a] = rays[k]->pos_q32[a];
        w[k].i = 0;
        w[k].ra = run_setup(rays[k], rays[k]->step_q32);
    }
    for (;;) {
        /* every ray's samples first, then their compositing: the loads and multiplies of
         * the four chunks can then overlap, and so can the four transmittance chains */
        int busy = 0, sampled[VL_GROUP];
        uint32_t q[VL_GROUP][VL_CHUNK], top[VL_GROUP][VL_CHUNK / 8];
        for (int k = 0; k < VL_GROUP; k++) {
            sampled[k] = 0;
            if (w[k].i < rays[k]->n && w[k].s.t > stop) {
                w[k].i += step_begin(ctx, &w[k].s, w[k].p, rays[k]->step_q32, &w[k].ra,
                                     rays[k]->n - w[k].i, stop, &taken, sm, m, chunked, g, q[k],
                                     top[k], &sampled[k]);
                busy = 1;
            }
        }
        if (!busy)
            break;
        for (int k = 0; k < VL_GROUP; k++)
            if (sampled[k])
                w[k].i += step_end(ctx, &w[k].s, w[k].p, rays[k]->step_q32, rays[k]->n - w[k].i,
                                   stop, &taken, m, g, q[k], top[k]);
    }
    for (int k = 0; k < VL_GROUP; k++)
        ray_back(ctx, rays[k], &w[k].s, acc[k], &taken, sm, m, g);
    return (uint32_t)taken;
}

ALWAYS_INLINE uint32_t ray_btf(const vl_loop_ctx *ctx, const vl_ray_fx *ray, vl_accum *acc,
                               vl_sampler sm, vl_compositor m)
{
    state s;
    uint32_t taken = 0;
    start(ctx, &s, 1, m);
    if (end_visible(ctx, ray, 1)) {
        partial(ctx, &s, sample(&ctx->vox, ray->end_pos_q32[1], sm), ray->end_len_q16[1], 1, m);
        taken++;
    }
    int64_t p[3];
    for (int a = 0; a < 3; a++)
        p[a] = ray->pos_q32[a] + (int64_t)ray->n * ray->step_q32[a];
    if (m == VL_COMPOSITE_PREINT) {
        for (int a = 0; a < 3; a++)
            p[a] -= ray->step_q32[a] / 2;
        uint32_t back = ray->n ? sample(&ctx->vox, p, sm) : 0;
        for (uint32_t i = 0; i < ray->n; i++) {
            retreat(p, ray->step_q32);
            uint32_t front = sample(&ctx->vox, p, sm);
            segment(ctx, &s, front, back, 1);
            back = front;
            taken++;
        }
    } else {
        int64_t back[3] = {-ray->step_q32[0], -ray->step_q32[1], -ray->step_q32[2]};
        retreat(p, ray->step_q32); /* the back-most interior sample */
        run_axes ra = run_setup(ray, back);
        for (uint32_t i = 0; i < ray->n;) {
            uint32_t e = brick_skip(ctx, p), k = run_length(p, &ra, e ? e : 1, ray->n - i);
            if (e) {
                jump(p, back, k);
                i += k;
                continue;
            }
            for (uint32_t end = i + k; i < end; i++) {
                interior(ctx, &s, sample(&ctx->vox, p, sm), 1, m);
                taken++;
                advance(p, back);
            }
        }
    }
    if (end_visible(ctx, ray, 0)) {
        partial(ctx, &s, sample(&ctx->vox, ray->end_pos_q32[0], sm), ray->end_len_q16[0], 1, m);
        taken++;
    }
    finish(ctx, &s, acc, 1, m);
    return taken;
}

/* ---- shell by shell ----------------------------------------------------------------- */

/* Sorts pixel indices by the shell their ray enters at (Shell's method: small, in place,
 * deterministic; ties keep any order, since pixels do not depend on each other). */
static void sort_by_k0(uint32_t *idx, uint32_t n, const vl_ray_fx *rays)
{
    static const uint32_t gaps[] = {701, 301, 132, 57, 23, 10, 4, 1};
    for (int g = 0; g < 8; g++)
        for (uint32_t i = gaps[g]; i < n; i++) {
            uint32_t v = idx[i], j = i;
            for (; j >= gaps[g] && rays[idx[j - gaps[g]]].k0 > rays[v].k0; j -= gaps[g])
                idx[j] = idx[j - gaps[g]];
            idx[j] = v;
        }
}

/* The first partial segment of every pixel, and its state before the interior samples;
 * the pixels with samples to take go into order[], sorted by the shell they enter at. */
ALWAYS_INLINE uint32_t shells_start(const vl_loop_ctx *ctx, const vl_ray_fx *rays, uint32_t n,
                                    vl_shell_pixel *st, uint32_t *order, uint64_t *taken,
                                    vl_sampler sm, vl_compositor m, int g)
{
    uint32_t stop = t_stop(ctx, m), n_order = 0;
    for (uint32_t i = 0; i < n; i++) {
        state s;
        const vl_ray_fx *ray = &rays[i];
        ray_front(ctx, ray, &s, taken, sm, m, g);
        st[i].t = s.t;
        for (int c = 0; c < 3; c++)
            st[i].c[c] = s.c[c];
        for (int a = 0; a < 3; a++)
            st[i].p_q32[a] = ray->pos_q32[a];
        st[i].k = ray->k0;
        st[i].left = s.t > stop ? ray->n : 0;
        if (st[i].left) {
            if (m == VL_COMPOSITE_PREINT) {
                for (int a = 0; a < 3; a++)
                    st[i].p_q32[a] -= ray->step_q32[a] / 2;
                st[i].front = sample(&ctx->vox, st[i].p_q32, sm);
            }
            order[n_order++] = i;
        }
    }
    sort_by_k0(order, n_order, rays);
    return n_order;
}

/* The last partial segment of every pixel, and its colour into acc. */
ALWAYS_INLINE void shells_finish(const vl_loop_ctx *ctx, const vl_ray_fx *rays, uint32_t n,
                                 const vl_shell_pixel *st, vl_accum *acc, uint64_t *taken,
                                 vl_sampler sm, vl_compositor m, int g)
{
    for (uint32_t i = 0; i < n; i++) {
        state s = {st[i].t, {st[i].c[0], st[i].c[1], st[i].c[2]}};
        ray_back(ctx, &rays[i], &s, &acc[i], taken, sm, m, g);
    }
}

/* Passes ahead a pixel can wait in (further jumps wait at the last and are put back). */
#define SHELL_RING 64
#define NO_PIXEL UINT32_MAX

/*
 * The k-th samples of all rays lie on one sphere around the eye (a plane, orthographic).
 * The loop runs over the shells front to back, VL_CHUNK of them at a time: in each pass
 * every pixel of the tile whose next sample lies on those shells takes its step there
 * (VL_CHUNK samples, or a jump over empty bricks, which can put it passes ahead),
 * and the tile's accumulators hold each pixel's brightness between passes. So the tile
 * reads the volume one slab of shells after the other. Each pixel sees its samples in
 * the same order, through the same steps and arithmetic as in ray_ftb, so the image is
 * bit for bit the ray caster's. The tile stops as soon as every pixel is opaque or done.
 */
ALWAYS_INLINE uint64_t shells_ftb(const vl_loop_ctx *ctx, const vl_ray_fx *rays, uint32_t n,
                                  vl_shell_pixel *st, vl_accum *acc, vl_sampler sm,
                                  vl_compositor m, int chunked, int g)
{
    uint64_t taken = 0;
    uint32_t stop = t_stop(ctx, m);
    /* acc is free until the end: it holds the pixels in the order their first shell comes */
    uint32_t *order = (uint32_t *)(void *)acc;
    uint32_t n_order = shells_start(ctx, rays, n, st, order, &taken, sm, m, g), next = 0;
    /* the pixels waiting for pass q are a list from wait[q % SHELL_RING], linked by next */
    uint32_t wait[SHELL_RING], waiting = 0;
    for (int b = 0; b < SHELL_RING; b++)
        wait[b] = NO_PIXEL;
    int64_t base = n_order ? rays[order[0]].k0 : 0, q = 0;
    while (next < n_order || waiting) {
        if (!waiting) /* nothing in between: go straight to the next entry */
            q = (rays[order[next]].k0 - base) / VL_CHUNK;
        int64_t k = base + q * VL_CHUNK; /* this pass: shells k .. k + VL_CHUNK - 1 */
        uint32_t list = wait[q % SHELL_RING];
        wait[q % SHELL_RING] = NO_PIXEL;
        for (; next < n_order && rays[order[next]].k0 < k + VL_CHUNK; next++, waiting++) {
            st[order[next]].next = list;
            list = order[next];
        }
        while (list != NO_PIXEL) {
            uint32_t i = list;
            vl_shell_pixel *px = &st[i];
            list = px->next;
            waiting--;
            if (px->k < k + VL_CHUNK) {
                const int64_t *d = rays[i].step_q32;
                int done;
                state s = {px->t, {px->c[0], px->c[1], px->c[2]}};
                if (m == VL_COMPOSITE_PREINT) {
                    /* pre-integrated segments span two samples: a shell at a time, no skipping */
                    advance(px->p_q32, d);
                    uint32_t back = sample(&ctx->vox, px->p_q32, sm);
                    segment(ctx, &s, px->front, back, 0);
                    px->front = back;
                    taken++;
                    px->k++;
                    done = --px->left == 0 || s.t <= stop;
                } else {
                    run_axes ra = run_setup(&rays[i], d);
                    uint32_t passed = ray_step(ctx, &s, px->p_q32, d, &ra, px->left, stop,
                                               &taken, sm, m, chunked, g);
                    px->k += passed;
                    px->left -= passed;
                    done = px->left == 0 || s.t <= stop;
                }
                px->t = s.t;
                for (int c = 0; c < 3; c++)
                    px->c[c] = s.c[c];
                if (done) {
                    px->left = 0;
                    continue;
                }
            }
            /* wait for the pass of the next sample: this one again, or a later one */
            waiting++;
            int64_t due = (px->k - base) / VL_CHUNK;
            if (due <= q) {
                px->next = list;
                list = i;
                continue;
            }
            if (due > q + SHELL_RING - 1)
                due = q + SHELL_RING - 1;
            px->next = wait[due % SHELL_RING];
            wait[due % SHELL_RING] = i;
        }
        q++;
        if (waiting && next == n_order) {
            /* skip the passes nobody waits for */
            int64_t empty = 0;
            while (empty < SHELL_RING - 1 && wait[(q + empty) % SHELL_RING] == NO_PIXEL)
                empty++;
            q += empty;
        }
    }
    shells_finish(ctx, rays, n, st, acc, &taken, sm, m, g);
    return taken;
}

/* ---- the specialisations: one per kind of the list (loop_kinds.h) -------------------- */

#define FTB_GREY(G) ((G) ? GREY : 0)

#define RAY_FTB(V, SMN, MN, SM, M, CH, G)                                                    \
    static uint32_t ftb##V##_##SMN##_##MN(const vl_loop_ctx *c, const vl_ray_fx *r, vl_accum *a) \
    {                                                                                         \
        return ray_ftb(c, r, a, SM, M, CH, FTB_GREY(G));                                      \
    }
#define SHELLS_FTB(V, SMN, MN, SM, M, CH, G)                                                 \
    static uint64_t shells##V##_##SMN##_##MN(const vl_loop_ctx *c, const vl_ray_fx *r,       \
                                             uint32_t n, vl_shell_pixel *st, vl_accum *a)     \
    {                                                                                         \
        return shells_ftb(c, r, n, st, a, SM, M, CH, FTB_GREY(G));                            \
    }
#define GROUP_FTB(V, SMN, MN, SM, M, CH, G)                                                  \
    static uint32_t group##V##_##SMN##_##MN(const vl_loop_ctx *c, const vl_ray_fx *const *r,  \
                                            vl_accum *const *a)                               \
    {                                                                                         \
        return group_ftb(c, r, a, SM, M, CH, FTB_GREY(G));                                    \
    }

/* The functions a kind has, by its LOOPS (loop_kinds.h), and its entry in the table. */
#define DEFINE_FTB_RGS(V, SMN, MN, SM, M, CH, G) \
    RAY_FTB(V, SMN, MN, SM, M, CH, G) GROUP_FTB(V, SMN, MN, SM, M, CH, G) SHELLS_FTB(V, SMN, MN, SM, M, CH, G)
#define DEFINE_FTB_RS(V, SMN, MN, SM, M, CH, G) \
    RAY_FTB(V, SMN, MN, SM, M, CH, G) SHELLS_FTB(V, SMN, MN, SM, M, CH, G)
#define DEFINE_BTF_R(V, SMN, MN, SM, M, CH, G)                                               \
    static uint32_t btf##V##_##SMN##_##MN(const vl_loop_ctx *c, const vl_ray_fx *r, vl_accum *a) \
    {                                                                                         \
        return ray_btf(c, r, a, SM, M);                                                       \
    }
#define ENTRY_FTB_RGS(V, SMN, MN) ftb##V##_##SMN##_##MN, group##V##_##SMN##_##MN, shells##V##_##SMN##_##MN
#define ENTRY_FTB_RS(V, SMN, MN) ftb##V##_##SMN##_##MN, NULL, shells##V##_##SMN##_##MN
#define ENTRY_BTF_R(V, SMN, MN) btf##V##_##SMN##_##MN, NULL, NULL

#define ORDER_FTB VL_FRONT_TO_BACK
#define ORDER_BTF VL_BACK_TO_FRONT

#define DEFINE_KIND(V, SMN, MN, SM, M, ORDER, CH, G, LOOPS) \
    DEFINE_##ORDER##_##LOOPS(V, SMN, MN, SM, M, CH, G)
VL_LOOP_KINDS(DEFINE_KIND)

#define TABLE_ENTRY(V, SMN, MN, SM, M, ORDER, CH, G, LOOPS) \
    {{SM, M, ORDER_##ORDER, CH, G}, ENTRY_##ORDER##_##LOOPS(V, SMN, MN)},
static const vl_loops loop_table[] = {VL_LOOP_KINDS(TABLE_ENTRY)};

void vl_chunk_steps_set(vl_chunk_steps *c, const int64_t d[3], size_t stride_y, size_t stride_z)
{
    const uint32_t stride[3] = {1, (uint32_t)stride_y, (uint32_t)stride_z};
    for (int j = 0; j < VL_CHUNK; j++)
        c->jd_at[j] = 0;
    for (int a = 0; a < 3; a++) {
        c->d[a] = d[a];
        for (int j = 0; j < VL_CHUNK; j++) {
            uint64_t jd = (uint64_t)d[a] * (uint64_t)j;
            c->jd_lo[a][j] = (uint32_t)jd;
            c->jd_at[j] += (uint32_t)(jd >> 32) * stride[a];
        }
    }
    c->valid = 1;
}

const vl_loops *vl_loops_find(vl_loop_kind k)
{
    for (size_t i = 0; i < sizeof loop_table / sizeof loop_table[0]; i++) {
        const vl_loop_kind *e = &loop_table[i].kind;
        if (e->sampler == k.sampler && e->compositor == k.compositor && e->order == k.order &&
            e->chunked == k.chunked && e->grey == k.grey)
            return &loop_table[i];
    }
    return NULL;
}
