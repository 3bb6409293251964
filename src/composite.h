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

/* The cell of the light volume holding position p_a (padded voxel index, Q32) on an
 * axis: the nearest cell, clamped to the volume. */
ALWAYS_INLINE size_t light_cell(const vl_effects_frame *fx, int64_t p_q32, int a)
{
    int64_t c = (p_q32 - ((int64_t)1 << 31)) >> (32 + fx->light_shift);
    c = c < 0 ? 0 : c;
    return (size_t)(c > fx->light_max[a] ? fx->light_max[a] : c);
}

/*
 * The effects at position p on a sample of opacity *alpha and premultiplied colour ca
 * (Q30): with shading ca becomes ca (ambient + diffuse max(0, n.l)) + alpha specular
 * max(0, n.h)^shininess, n the nearest voxel's normal (and alpha, ca scaled by its
 * gradient magnitude with gradient opacity); with scattering alpha albedo p E T_L is
 * added, T_L the nearest light cell's. Integer only; the same bits everywhere.
 */
ALWAYS_INLINE void lit(const vl_loop_ctx *ctx, const int64_t p[3], uint32_t *alpha, uint32_t ca[3],
                       vl_compositor m)
{
    const vl_effects_frame *fx = ctx->fx;
    uint32_t a = *alpha;
    if (shades(m)) {
        size_t ix = (size_t)((p[0] + VL_ROUND_NEAREST_Q32) >> 32);
        size_t iy = (size_t)((p[1] + VL_ROUND_NEAREST_Q32) >> 32);
        size_t iz = (size_t)((p[2] + VL_ROUND_NEAREST_Q32) >> 32);
        uint32_t w = fx->normal[ix + iy * ctx->vox.stride_y + iz * ctx->vox.stride_z];
        if (gradient_opacity(m)) {
            uint32_t g = fx->gop_q30[w >> 24];
            a = vl_mul_q30(a, g);
            for (int c = 0; c < 3; c++)
                ca[c] = vl_mul_q30(ca[c], g);
        }
        int32_t nx = (int8_t)(w & 0xff), ny = (int8_t)(w >> 8 & 0xff),
                nz = (int8_t)(w >> 16 & 0xff);
        uint32_t dl = clamp_q20(nx * fx->l_q20[0] + ny * fx->l_q20[1] + nz * fx->l_q20[2]);
        uint32_t dh = clamp_q20(nx * fx->h_q20[0] + ny * fx->h_q20[1] + nz * fx->h_q20[2]);
        uint32_t f = fx->ambient_q30 +
                     (uint32_t)(((uint64_t)fx->diffuse_q30 * dl + ((uint32_t)1 << 19)) >> 20);
        uint32_t sa = vl_mul_q30(a, fx->specular_q30[(dh + (1u << 7)) >> (20 - VL_SHADE_BITS)]);
        for (int c = 0; c < 3; c++)
            ca[c] = vl_mul_q30(ca[c], f) + sa;
    }
    if (scatters(m)) {
        size_t cell = light_cell(fx, p[0], 0) + light_cell(fx, p[1], 1) * fx->light_stride_y +
                      light_cell(fx, p[2], 2) * fx->light_stride_z;
        uint32_t at = (uint32_t)(((uint64_t)a * fx->light_q15[cell] + VL_ROUND_NEAREST_Q15U) >> 15);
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
