/* Internal: compositing one sample into a ray's state, in the preset's format. This is
 * the one interface between the sample loops and the optics: every loop goes through
 * start, interior, segment, partial and finish (see docs/architecture.md for how a
 * per-sample effect plugs in here as a new compositor of the loop-kind list). */
#ifndef VL_COMPOSITE_H
#define VL_COMPOSITE_H

#include "precision.h"
#include "raycast.h"
#include "vl_fixed.h"

#ifndef ALWAYS_INLINE
#define ALWAYS_INLINE static inline __attribute__((always_inline))
#endif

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

/* Which effects a compositor has (the effects' compositors are Q30). */
ALWAYS_INLINE int has_effect(vl_compositor m)
{
    return m >= VL_COMPOSITE_SHADED;
}

ALWAYS_INLINE int shades(vl_compositor m)
{
    return m == VL_COMPOSITE_SHADED || m == VL_COMPOSITE_SHADED_GOP ||
           m == VL_COMPOSITE_SHADED_SCATTER || m == VL_COMPOSITE_SHADED_GOP_SCATTER;
}

ALWAYS_INLINE int gradient_opacity(vl_compositor m)
{
    return m == VL_COMPOSITE_SHADED_GOP || m == VL_COMPOSITE_SHADED_GOP_SCATTER;
}

ALWAYS_INLINE int scatters(vl_compositor m)
{
    return m == VL_COMPOSITE_SCATTER || m == VL_COMPOSITE_SHADED_SCATTER ||
           m == VL_COMPOSITE_SHADED_GOP_SCATTER;
}

ALWAYS_INLINE uint32_t clamp_q20(int32_t x)
{
    return x < 0 ? 0u : x > (1 << 20) ? 1u << 20 : (uint32_t)x;
}

/* Where position p_q32 (padded voxel index, Q32) falls among the light cells on axis a:
 * the lower of the two cells whose centres bracket it, the upper one and the upper's Q15
 * weight (the weights of sample.h). Cell c's centre is voxel c g + (g - 1) / 2 (unpadded),
 * so the cell coordinate is (p - (g + 1) / 2) / g; beyond the outer centres both cells are
 * the edge cell (clamp to edge). */
ALWAYS_INLINE void light_span(const vl_effects_frame *fx, int64_t p_q32, int a, size_t *c0,
                              size_t *c1, int32_t *w_q15)
{
    int64_t u = (p_q32 - ((((int64_t)1 << fx->light_shift) + 1) << 31)) >> fx->light_shift;
    int64_t c = u >> 32, top = fx->light_max[a];
    *w_q15 = (int32_t)((uint64_t)u >> VL_WEIGHT_SHIFT) & 0x7fff;
    if (c < 0) {
        *c0 = *c1 = 0;
    } else if (c >= top) {
        *c0 = *c1 = (size_t)top;
    } else {
        *c0 = (size_t)c;
        *c1 = (size_t)c + 1;
    }
}

/* The light transmittance at p (Q15), trilinear from the eight light cells around it. */
ALWAYS_INLINE int32_t light_t_q15(const vl_effects_frame *fx, const int64_t p[3])
{
    size_t x0, x1, y0, y1, z0, z1;
    int32_t wx, wy, wz;
    light_span(fx, p[0], 0, &x0, &x1, &wx);
    light_span(fx, p[1], 1, &y0, &y1, &wy);
    light_span(fx, p[2], 2, &z0, &z1, &wz);
    const uint16_t *t = fx->light_q15;
    size_t r00 = y0 * fx->light_stride_y + z0 * fx->light_stride_z,
           r10 = y1 * fx->light_stride_y + z0 * fx->light_stride_z,
           r01 = y0 * fx->light_stride_y + z1 * fx->light_stride_z,
           r11 = y1 * fx->light_stride_y + z1 * fx->light_stride_z;
    int32_t a0 = vl_lerp_q15(t[r00 + x0], t[r00 + x1], wx),
            a1 = vl_lerp_q15(t[r10 + x0], t[r10 + x1], wx),
            b0 = vl_lerp_q15(t[r01 + x0], t[r01 + x1], wx),
            b1 = vl_lerp_q15(t[r11 + x0], t[r11 + x1], wx);
    return vl_lerp_q15(vl_lerp_q15(a0, a1, wy), vl_lerp_q15(b0, b1, wy), wz);
}

/* Byte s of word w: a normal component times the magnitude byte (the gradient, up to
 * 127 * 255), or the magnitude byte times 256. */
ALWAYS_INLINE int32_t nbyte(uint32_t w, int s, int is_signed)
{
    return is_signed ? (int32_t)(int8_t)(w >> s & 0xff) * (int32_t)(w >> 24)
                     : (int32_t)(w >> s & 0xff) * 256;
}

/* Scales the interpolated gradient (nx, ny, nz) to the length 32512 (1 in Q15 with
 * 127 * 256 = 1); 0 stays 0. */
ALWAYS_INLINE void renormalise(const vl_effects_frame *fx, int32_t *nx, int32_t *ny, int32_t *nz)
{
    uint32_t m = (uint32_t)(*nx * *nx) + (uint32_t)(*ny * *ny) + (uint32_t)(*nz * *nz);
    if (!m)
        return;
    int k = 0; /* m 4^k in [2^30, 2^32) */
    if (m < (1u << 16)) {
        m <<= 16;
        k += 8;
    }
    if (m < (1u << 24)) {
        m <<= 8;
        k += 4;
    }
    if (m < (1u << 28)) {
        m <<= 4;
        k += 2;
    }
    if (m < (1u << 30)) {
        m <<= 2;
        k += 1;
    }
    int64_t sc = fx->renorm[(m >> 22) - 256];
    int sh = 31 - k;
    int64_t half = (int64_t)1 << (sh - 1);
    *nx = (int32_t)((*nx * sc + half) >> sh);
    *ny = (int32_t)((*ny * sc + half) >> sh);
    *nz = (int32_t)((*nz * sc + half) >> sh);
}

/* Byte s of the normal words at i, i + 1, i + sy, i + sy + 1 (and the same at + sz),
 * trilinear with the weights of p: the normal components in Q15 (127 * 256 = 1), the
 * magnitude byte times 256. */
ALWAYS_INLINE int32_t normal_lerp(const uint32_t *n, size_t sy, size_t sz, int s, int is_signed,
                                  int32_t wx, int32_t wy, int32_t wz)
{
    const uint32_t *a = n, *b = n + sz;
    int32_t a0 = vl_lerp_q15(nbyte(a[0], s, is_signed), nbyte(a[1], s, is_signed), wx),
            a1 = vl_lerp_q15(nbyte(a[sy], s, is_signed), nbyte(a[sy + 1], s, is_signed), wx),
            b0 = vl_lerp_q15(nbyte(b[0], s, is_signed), nbyte(b[1], s, is_signed), wx),
            b1 = vl_lerp_q15(nbyte(b[sy], s, is_signed), nbyte(b[sy + 1], s, is_signed), wx);
    return vl_lerp_q15(vl_lerp_q15(a0, a1, wy), vl_lerp_q15(b0, b1, wy), wz);
}

/*
 * The effects at position p on a sample of opacity *alpha and premultiplied colour ca
 * (Q30): with shading ca becomes ca (ambient + diffuse max(0, n.l)) + alpha specular
 * max(0, n.h)^shininess, n the normal interpolated trilinearly from the eight voxels'
 * words around p (and alpha, ca scaled by the interpolated gradient magnitude with
 * gradient opacity); with scattering alpha albedo p E T_L is added, T_L interpolated
 * trilinearly from the eight light cells around p. Integer only; the same bits everywhere.
 */
ALWAYS_INLINE void lit(const vl_loop_ctx *ctx, const int64_t p[3], uint32_t *alpha, uint32_t ca[3],
                       vl_compositor m)
{
    const vl_effects_frame *fx = ctx->fx;
    uint32_t a = *alpha;
    if (shades(m)) {
        size_t ix = (size_t)(p[0] >> 32), iy = (size_t)(p[1] >> 32), iz = (size_t)(p[2] >> 32);
        size_t sy = ctx->vox.stride_y, sz = ctx->vox.stride_z;
        const uint32_t *w = fx->normal + ix + iy * sy + iz * sz;
        int32_t wx = (int32_t)((uint64_t)p[0] >> VL_WEIGHT_SHIFT) & 0x7fff;
        int32_t wy = (int32_t)((uint64_t)p[1] >> VL_WEIGHT_SHIFT) & 0x7fff;
        int32_t wz = (int32_t)((uint64_t)p[2] >> VL_WEIGHT_SHIFT) & 0x7fff;
        if (gradient_opacity(m)) {
            int32_t mag = normal_lerp(w, sy, sz, 24, 0, wx, wy, wz);
            uint32_t g = fx->gop_q30[(mag + 128) >> 8];
            a = vl_mul_q30(a, g);
            for (int c = 0; c < 3; c++)
                ca[c] = vl_mul_q30(ca[c], g);
        }
        /* the gradient, renormalised to Q15 (127 * 256 = 1), times the Q7-scaled l, h:
         * the cosines in Q28 */
        int32_t nx = normal_lerp(w, sy, sz, 0, 1, wx, wy, wz),
                ny = normal_lerp(w, sy, sz, 8, 1, wx, wy, wz),
                nz = normal_lerp(w, sy, sz, 16, 1, wx, wy, wz);
        renormalise(fx, &nx, &ny, &nz);
        int64_t dl64 = (int64_t)nx * fx->l_q20[0] + (int64_t)ny * fx->l_q20[1] +
                       (int64_t)nz * fx->l_q20[2];
        int64_t dh64 = (int64_t)nx * fx->h_q20[0] + (int64_t)ny * fx->h_q20[1] +
                       (int64_t)nz * fx->h_q20[2];
        uint32_t dl = clamp_q20((int32_t)((dl64 + 128) >> 8));
        uint32_t dh = clamp_q20((int32_t)((dh64 + 128) >> 8));
        uint32_t f = fx->ambient_q30 +
                     (uint32_t)(((uint64_t)fx->diffuse_q30 * dl + ((uint32_t)1 << 19)) >> 20);
        uint32_t sa = vl_mul_q30(a, fx->specular_q30[(dh + (1u << 7)) >> (20 - VL_SHADE_BITS)]);
        for (int c = 0; c < 3; c++)
            ca[c] = vl_mul_q30(ca[c], f) + sa;
    }
    if (scatters(m)) {
        uint32_t tl = (uint32_t)light_t_q15(fx, p);
        uint32_t at = (uint32_t)(((uint64_t)a * tl + VL_ROUND_NEAREST_Q15U) >> 15);
        for (int c = 0; c < 3; c++)
            ca[c] += vl_mul_q30(at, fx->scatter_q30[c]);
    }
    *alpha = a;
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

/* An interior sample of value q16 at p: one table lookup (and the effects at p). */
ALWAYS_INLINE void interior(const vl_loop_ctx *ctx, state *s, uint32_t q16, const int64_t p[3],
                            int f, vl_compositor m)
{
    const vl_tf_table *tf = ctx->tf;
    if (has_effect(m)) {
        const vl_tf_step_entry *e = &tf->step[(q16 + VL_TF_ROUND) >> VL_TF_SHIFT];
        uint32_t alpha = e->alpha_q30, ca[3] = {e->ca_q30[0], e->ca_q30[1], e->ca_q30[2]};
        lit(ctx, p, &alpha, ca, m);
        blend_q30(s, alpha, ca, f);
        return;
    }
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
        m == VL_COMPOSITE_Q15
            ? &tf->step16[(q16 + VL_TF_ROUND) >> VL_TF_SHIFT]
            : &tf->fast16[(q16 + (1u << (VL_FAST_TF_SHIFT - 1))) >> VL_FAST_TF_SHIFT];
    uint32_t c[3] = {e->c_q15[0], e->c_q15[1], e->c_q15[2]};
    blend_q15(s, e->alpha_q15, c, f);
}

/* A pre-integrated segment from value front to value back. */
ALWAYS_INLINE void segment(const vl_loop_ctx *ctx, state *s, uint32_t front, uint32_t back, int btf)
{
    const vl_tf_step_entry *e =
        &ctx->preint[((front + VL_PREINT_ROUND) >> VL_PREINT_SHIFT) * VL_PREINT_SIZE +
                     ((back + VL_PREINT_ROUND) >> VL_PREINT_SHIFT)];
    blend_q30(s, e->alpha_q30, e->ca_q30, btf);
}

/* A partial segment at p: opacity from the extinction and the true length. */
ALWAYS_INLINE void partial(const vl_loop_ctx *ctx, state *s, uint32_t q16, const int64_t p[3],
                           uint32_t len_q16, int f, vl_compositor m)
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
    if (has_effect(m))
        lit(ctx, p, &alpha, col, m);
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

#endif
