/* The sample loops: integer only (built with -mgeneral-regs-only for aarch64 to prove it). */
#include "raycast.h"
#include "vl_fixed.h"

static inline uint32_t sample_trilinear(const vl_voxels *v, const int64_t p[3])
{
    size_t ix = (size_t)(p[0] >> 32), iy = (size_t)(p[1] >> 32), iz = (size_t)(p[2] >> 32);
    int32_t wx = (int32_t)((uint64_t)p[0] >> VL_WEIGHT_SHIFT) & 0x7fff;
    int32_t wy = (int32_t)((uint64_t)p[1] >> VL_WEIGHT_SHIFT) & 0x7fff;
    int32_t wz = (int32_t)((uint64_t)p[2] >> VL_WEIGHT_SHIFT) & 0x7fff;
    const uint16_t *a = v->q16 + ix + iy * v->stride_y + iz * v->stride_z;
    const uint16_t *b = a + v->stride_z;
    size_t sy = v->stride_y;
    int32_t a0 = vl_lerp_q15(a[0], a[1], wx), a1 = vl_lerp_q15(a[sy], a[sy + 1], wx);
    int32_t b0 = vl_lerp_q15(b[0], b[1], wx), b1 = vl_lerp_q15(b[sy], b[sy + 1], wx);
    return (uint32_t)vl_lerp_q15(vl_lerp_q15(a0, a1, wy), vl_lerp_q15(b0, b1, wy), wz);
}

static inline uint32_t sample_nearest(const vl_voxels *v, const int64_t p[3])
{
    size_t ix = (size_t)((p[0] + VL_ROUND_NEAREST_Q32) >> 32);
    size_t iy = (size_t)((p[1] + VL_ROUND_NEAREST_Q32) >> 32);
    size_t iz = (size_t)((p[2] + VL_ROUND_NEAREST_Q32) >> 32);
    return v->q16[ix + iy * v->stride_y + iz * v->stride_z];
}

static inline uint32_t tf_index(uint32_t q16)
{
    return (q16 + VL_TF_ROUND) >> VL_TF_SHIFT;
}

/* Front to back: C += T a c; T *= 1 - a. */
static inline void ftb(vl_accum *acc, uint32_t alpha_q30, const uint32_t ca_q30[3])
{
    for (int c = 0; c < 3; c++)
        acc->c_q30[c] += vl_mul_q30(acc->t_q30, ca_q30[c]);
    acc->t_q30 = vl_mul_q30(acc->t_q30, VL_ONE_Q30 - alpha_q30);
}

/* Back to front, as the lecture gives it: B = a c + (1 - a) B. */
static inline void btf(vl_accum *acc, uint32_t alpha_q30, const uint32_t ca_q30[3])
{
    for (int c = 0; c < 3; c++)
        acc->c_q30[c] = vl_mul_q30(acc->c_q30[c], VL_ONE_Q30 - alpha_q30) + ca_q30[c];
    acc->t_q30 = vl_mul_q30(acc->t_q30, VL_ONE_Q30 - alpha_q30);
}

/* A partial segment: its opacity from the extinction and its true length. */
static inline void segment_opacity(const vl_tf_rho_entry *e, uint32_t len_q16,
                                   uint32_t *alpha_q30, uint32_t ca_q30[3])
{
    *alpha_q30 = vl_segment_alpha_q30(e->rho_q40, len_q16);
    for (int c = 0; c < 3; c++)
        ca_q30[c] = vl_mul_q30(e->c_q30[c], *alpha_q30);
}

#define DEFINE_LOOPS(SAMPLE, NAME)                                                          \
    static uint32_t ftb_##NAME(const vl_loop_ctx *ctx, const vl_ray_fx *ray, vl_accum *acc) \
    {                                                                                       \
        const vl_voxels *vox = &ctx->vox;                                                   \
        const vl_tf_table *tf = ctx->tf;                                                    \
        uint32_t taken = 0, alpha, ca[3];                                                   \
        acc->c_q30[0] = acc->c_q30[1] = acc->c_q30[2] = 0;                                  \
        acc->t_q30 = VL_ONE_Q30;                                                            \
        if (ray->end_len_q16[0]) {                                                          \
            segment_opacity(&tf->rho[tf_index(SAMPLE(vox, ray->end_pos_q32[0]))],           \
                            ray->end_len_q16[0], &alpha, ca);                               \
            ftb(acc, alpha, ca);                                                            \
            taken++;                                                                        \
        }                                                                                   \
        int64_t p[3] = {ray->pos_q32[0], ray->pos_q32[1], ray->pos_q32[2]};                 \
        for (uint32_t i = 0; i < ray->n && acc->t_q30 > ctx->t_stop_q30; i++) {             \
            const vl_tf_step_entry *e = &tf->step[tf_index(SAMPLE(vox, p))];                \
            ftb(acc, e->alpha_q30, e->ca_q30);                                              \
            p[0] += ray->step_q32[0];                                                       \
            p[1] += ray->step_q32[1];                                                       \
            p[2] += ray->step_q32[2];                                                       \
            taken++;                                                                        \
        }                                                                                   \
        if (ray->end_len_q16[1] && acc->t_q30 > ctx->t_stop_q30) {                          \
            segment_opacity(&tf->rho[tf_index(SAMPLE(vox, ray->end_pos_q32[1]))],           \
                            ray->end_len_q16[1], &alpha, ca);                               \
            ftb(acc, alpha, ca);                                                            \
            taken++;                                                                        \
        }                                                                                   \
        for (int c = 0; c < 3; c++)                                                         \
            acc->c_q30[c] += vl_mul_q30(acc->t_q30, ctx->background_q30[c]);                \
        return taken;                                                                       \
    }                                                                                       \
    static uint32_t btf_##NAME(const vl_loop_ctx *ctx, const vl_ray_fx *ray, vl_accum *acc) \
    {                                                                                       \
        const vl_voxels *vox = &ctx->vox;                                                   \
        const vl_tf_table *tf = ctx->tf;                                                    \
        uint32_t taken = 0, alpha, ca[3];                                                   \
        for (int c = 0; c < 3; c++)                                                         \
            acc->c_q30[c] = ctx->background_q30[c];                                         \
        acc->t_q30 = VL_ONE_Q30;                                                            \
        if (ray->end_len_q16[1]) {                                                          \
            segment_opacity(&tf->rho[tf_index(SAMPLE(vox, ray->end_pos_q32[1]))],           \
                            ray->end_len_q16[1], &alpha, ca);                               \
            btf(acc, alpha, ca);                                                            \
            taken++;                                                                        \
        }                                                                                   \
        int64_t p[3];                                                                       \
        for (int a = 0; a < 3; a++)                                                         \
            p[a] = ray->pos_q32[a] + (int64_t)ray->n * ray->step_q32[a];                    \
        for (uint32_t i = 0; i < ray->n; i++) {                                             \
            p[0] -= ray->step_q32[0];                                                       \
            p[1] -= ray->step_q32[1];                                                       \
            p[2] -= ray->step_q32[2];                                                       \
            const vl_tf_step_entry *e = &tf->step[tf_index(SAMPLE(vox, p))];                \
            btf(acc, e->alpha_q30, e->ca_q30);                                              \
            taken++;                                                                        \
        }                                                                                   \
        if (ray->end_len_q16[0]) {                                                          \
            segment_opacity(&tf->rho[tf_index(SAMPLE(vox, ray->end_pos_q32[0]))],           \
                            ray->end_len_q16[0], &alpha, ca);                               \
            btf(acc, alpha, ca);                                                            \
            taken++;                                                                        \
        }                                                                                   \
        return taken;                                                                       \
    }

DEFINE_LOOPS(sample_trilinear, trilinear)
DEFINE_LOOPS(sample_nearest, nearest)

vl_ray_loop vl_raycast_loop(vl_loop_kind kind)
{
    static const vl_ray_loop loops[VL_LOOP_COUNT] = {
        [VL_LOOP_FTB_TRILINEAR] = ftb_trilinear,
        [VL_LOOP_FTB_NEAREST] = ftb_nearest,
        [VL_LOOP_BTF_TRILINEAR] = btf_trilinear,
        [VL_LOOP_BTF_NEAREST] = btf_nearest,
    };
    return (unsigned)kind < VL_LOOP_COUNT ? loops[kind] : 0;
}
