/* The AVX-512 backend (x86-64 with AVX-512 F, DQ and BW): a chunk of z-pair samples in
 * one call, rays set up eight at a time; the rest as the AVX2 backend does it. */
#include "backend.h"
#include "backend_x86.h"

#if VL_HAVE_AVX2
#include <immintrin.h>
#include "setup_parts.h"
#include "vl_fixed.h"

/*
 * A chunk in one call on CPUs with AVX-512 (F, DQ, BW): sample8_avx2's values on sixteen
 * lanes (the same bits: its arithmetic, except the Q15 lerps along x, done by an exact
 * equivalent), for 8-bit data (its z-pairs, or its bytes by four gathers). Nearly
 * half the instructions of two 8-lane calls, yet only 2-4 % faster: the loop around the
 * sampler and the loads take as long.
 */
#define AVX512 __attribute__((target("avx512f,avx512dq,avx512bw"), always_inline)) static inline
_Static_assert(VL_CHUNK == 16, "the 16-lane sampler takes a chunk at once");

AVX512 __m512i lerp16(__m512i a, __m512i b, __m512i w, int q8)
{
    __m512i round = _mm512_set1_epi32(q8 ? VL_ROUND_NEAREST_Q8 : VL_ROUND_NEAREST_Q15);
    __m512i t = _mm512_add_epi32(_mm512_mullo_epi32(_mm512_sub_epi32(b, a), w), round);
    return _mm512_add_epi32(a, q8 ? _mm512_srai_epi32(t, 8) : _mm512_srai_epi32(t, 15));
}

/* The chunk's samples from p on, from the z-pairs or (bytes) an 8-bit volume's bytes,
 * with the offsets from the table c (an orthographic view's) or computed; the largest of
 * each eight into top. */
AVX512 void chunk16_avx512(const vl_voxels *v, const int64_t p[3], const int64_t d[3],
                           const vl_chunk_steps *c, int q8, int bytes, uint32_t out[VL_CHUNK],
                           uint32_t top[VL_CHUNK / 8])
{
    __m512i w[3], at;
    const long long stride[3] = {1, (long long)v->stride_y, (long long)v->stride_z};
    if (c) {
        /*
         * The voxel offset of p + j d modulo 2^32 (all the index needs: see voxel_index)
         * without 64-bit lanes: the high words of p + j d are p's plus j d's plus the carry
         * out of the low words, so the offset is p's (one scalar sum), the table's jd_at[j]
         * and a stride per axis whose low words carried. Fewer steps from p to the gathers.
         */
        uint32_t base = 0;
        for (int a = 0; a < 3; a++)
            base += (uint32_t)((uint64_t)p[a] >> 32) * (uint32_t)stride[a];
        at = _mm512_add_epi32(_mm512_set1_epi32((int)base),
                              _mm512_loadu_si512((const void *)c->jd_at));
        for (int a = 0; a < 3; a++) {
            __m512i lo = _mm512_set1_epi32((int)(uint32_t)p[a]);
            __m512i f = _mm512_add_epi32(lo, _mm512_loadu_si512((const void *)c->jd_lo[a]));
            __mmask16 carry = _mm512_cmplt_epu32_mask(f, lo);
            at = _mm512_mask_add_epi32(at, carry, at, _mm512_set1_epi32((int)stride[a]));
            w[a] = q8 ? _mm512_srli_epi32(f, 24) : _mm512_srli_epi32(f, VL_WEIGHT_SHIFT);
        }
    } else {
        /* positions in 64-bit lanes, two vectors per axis; indices and weights in 32-bit
         * ones */
        __m512i at64[2] = {_mm512_setzero_si512(), _mm512_setzero_si512()};
        for (int a = 0; a < 3; a++) {
            long long u = d[a];
            __m512i pos[2], pa = _mm512_set1_epi64(p[a]);
            pos[0] = _mm512_add_epi64(
                pa, _mm512_mullo_epi64(_mm512_set1_epi64(u),
                                       _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7)));
            pos[1] = _mm512_add_epi64(pos[0], _mm512_set1_epi64(8 * u));
            __m512i f = _mm512_inserti64x4(_mm512_castsi256_si512(_mm512_cvtepi64_epi32(pos[0])),
                                           _mm512_cvtepi64_epi32(pos[1]), 1);
            w[a] = q8 ? _mm512_srli_epi32(f, 24) : _mm512_srli_epi32(f, VL_WEIGHT_SHIFT);
            for (int h = 0; h < 2; h++) {
                __m512i i = _mm512_srli_epi64(pos[h], 32);
                at64[h] = _mm512_add_epi64(
                    at64[h], a ? _mm512_mul_epu32(i, _mm512_set1_epi64(stride[a])) : i);
            }
        }
        at = _mm512_inserti64x4(_mm512_castsi256_si512(_mm512_cvtepi64_epi32(at64[0])),
                                _mm512_cvtepi64_epi32(at64[1]), 1);
    }
    at = _mm512_min_epu32(at, _mm512_set1_epi32((int)v->last_corner));
    const __m512i low = _mm512_set1_epi32(0x00ff00ff), high = _mm512_set1_epi32((int)0xff00ff00u);
    const __m512i lo16 = _mm512_set1_epi32(0xffff);
    __m512i x0[4], x1[4], lx[4];
    /* Q15's lerps along x by one multiply-add from the bytes, as zpair_lerp_x_q15 */
    const __m512i wpair = _mm512_or_si512(
        _mm512_slli_epi32(w[0], 16),
        _mm512_and_si512(_mm512_sub_epi32(_mm512_setzero_si512(), w[0]), lo16));
    for (int y = 0; y < (bytes ? 4 : 0); y++) {
        /* from the bytes: 32 bits at each of the four rows, the voxel's byte and its
         * x-neighbour's the low two, each times 256 its q16 */
        const size_t off[4] = {0, v->stride_y, v->stride_z, v->stride_y + v->stride_z};
        __m512i row = _mm512_i32gather_epi32(_mm512_add_epi32(at, _mm512_set1_epi32((int)off[y])),
                                             (const void *)v->u8, 1);
        x0[y] = _mm512_slli_epi32(_mm512_and_si512(row, _mm512_set1_epi32(0xff)), 8);
        x1[y] = _mm512_and_si512(row, _mm512_set1_epi32(0xff00));
    }
    for (int y = 0; y < (bytes ? 0 : 2); y++) {
        __m512i row = _mm512_i32gather_epi32(at, (const void *)v->zpair, 2);
        at = _mm512_add_epi32(at, _mm512_set1_epi32((int)v->stride_y));
        if (!q8) {
            __m512i pz0 = _mm512_and_si512(row, low);                       /* at z */
            __m512i pz1 = _mm512_and_si512(_mm512_srli_epi32(row, 8), low); /* at z + 1 */
            const __m512i r64 = _mm512_set1_epi32(64);
            lx[y] = _mm512_add_epi32(
                _mm512_slli_epi32(_mm512_and_si512(row, _mm512_set1_epi32(0xff)), 8),
                _mm512_srai_epi32(_mm512_add_epi32(_mm512_madd_epi16(pz0, wpair), r64), 7));
            lx[2 + y] = _mm512_add_epi32(
                _mm512_and_si512(row, _mm512_set1_epi32(0xff00)),
                _mm512_srai_epi32(_mm512_add_epi32(_mm512_madd_epi16(pz1, wpair), r64), 7));
            continue;
        }
        __m512i zlo = _mm512_slli_epi32(_mm512_and_si512(row, low), 8); /* at z */
        __m512i zhi = _mm512_and_si512(row, high);                      /* at z + 1 */
        x0[y] = _mm512_and_si512(zlo, lo16);
        x1[y] = _mm512_srli_epi32(zlo, 16);
        x0[2 + y] = _mm512_and_si512(zhi, lo16);
        x1[2 + y] = _mm512_srli_epi32(zhi, 16);
    }
    if (q8 || bytes)
        for (int k = 0; k < 4; k++)
            lx[k] = lerp16(x0[k], x1[k], w[0], q8);
    __m512i val = lerp16(lerp16(lx[0], lx[1], w[1], q8), lerp16(lx[2], lx[3], w[1], q8), w[2], q8);
    _mm512_storeu_si512((void *)out, val);
    top[0] = _mm512_mask_reduce_max_epu32(0x00ff, val);
    top[1] = _mm512_mask_reduce_max_epu32(0xff00, val);
}

#define SAMPLE_CHUNK16(NAME, Q8, BYTES)                                                            \
    __attribute__((target("avx512f,avx512dq,avx512bw"), noinline)) static void NAME(               \
        const vl_voxels *v, const int64_t p[3], const int64_t d[3], const vl_chunk_steps *steps,   \
        uint32_t out[VL_CHUNK], uint32_t top[VL_CHUNK / 8])                                        \
    {                                                                                              \
        int shared = steps->valid && steps->d[0] == d[0] && steps->d[1] == d[1] &&                 \
                     steps->d[2] == d[2];                                                          \
        if (shared) /* two calls, so that each is compiled for its own kind of offsets */          \
            chunk16_avx512(v, p, d, steps, Q8, BYTES, out, top);                                   \
        else                                                                                       \
            chunk16_avx512(v, p, d, NULL, Q8, BYTES, out, top);                                    \
    }
SAMPLE_CHUNK16(sample16_q15_zpair, 0, 0)
SAMPLE_CHUNK16(sample16_q8_zpair, 1, 0)
SAMPLE_CHUNK16(sample16_q15_bytes, 0, 1)
SAMPLE_CHUNK16(sample16_q8_bytes, 1, 1)

/* ---- ray set-up ------------------------------------------------------------------------ */

/* The same for eight pixels px .. px + 7 on CPUs with AVX-512: the same
 * operations lane by lane (compare masks for the blends; the floor by roundscale, +0
 * added for floor_fast's -0), so the same bits. */
#define SETUP_AVX512 __attribute__((target("avx512f,avx512dq"), always_inline)) static inline

SETUP_AVX512 __m512d floor_fast8(__m512d x)
{
    return _mm512_add_pd(_mm512_roundscale_pd(x, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC),
                         _mm512_setzero_pd());
}

SETUP_AVX512 __m512d ceil_fast8(__m512d x)
{
    const __m512d sign = _mm512_set1_pd(-0.0);
    return _mm512_xor_pd(floor_fast8(_mm512_xor_pd(x, sign)), sign);
}

SETUP_AVX512 void to_index8(const vl_setup_frame *f, const __m512d o[3], const double d[3],
                            __m512d t, int64_t out[3][8])
{
    const __m512d half = _mm512_set1_pd(0.5), magic = _mm512_set1_pd(4503599627370496.0);
    for (int a = 0; a < 3; a++) {
        __m512d at = _mm512_add_pd(o[a], _mm512_mul_pd(t, _mm512_set1_pd(d[a])));
        __m512d u = _mm512_add_pd(_mm512_mul_pd(at, _mm512_set1_pd(f->inv_spacing[a])), half);
        __m512d hi = _mm512_set1_pd(f->index_hi[a]);
        __mmask8 below = _mm512_cmp_pd_mask(u, half, _CMP_LT_OQ),
                 above = _mm512_cmp_pd_mask(u, hi, _CMP_GT_OQ);
        u = _mm512_mask_blend_pd(below, _mm512_mask_blend_pd(above, u, hi), half);
        __m512d f = floor_fast8(
            _mm512_add_pd(_mm512_mul_pd(u, _mm512_set1_pd(4294967296.0)), half));
        __m512i q = _mm512_sub_epi64(_mm512_castpd_si512(_mm512_add_pd(f, magic)),
                                     _mm512_castpd_si512(magic));
        _mm512_storeu_si512((void *)out[a], q);
    }
}

__attribute__((target("avx512f,avx512dq"))) static unsigned setup8_avx512(const vl_setup_frame *f,
                                                                          uint32_t px, uint32_t py,
                                                                          vl_ray_fx *const ray[])
{
    const vl_camera *cam = &f->cam;
    const double *d = cam->forward;
    __m512d pxd = _mm512_add_pd(_mm512_set1_pd((double)px), _mm512_setr_pd(0, 1, 2, 3, 4, 5, 6, 7));
    __m512d sx = _mm512_mul_pd(
        _mm512_sub_pd(_mm512_add_pd(pxd, _mm512_set1_pd(0.5)), _mm512_set1_pd(0.5 * cam->width)),
        _mm512_set1_pd(cam->pixel));
    double sy = (0.5 * cam->height - (double)py - 0.5) * cam->pixel;
    __m512d o[3], lo = _mm512_set1_pd(cam->t_min), hi = _mm512_set1_pd(HUGE_VAL);
    for (int i = 0; i < 3; i++) {
        o[i] = _mm512_add_pd(_mm512_add_pd(_mm512_set1_pd(cam->eye[i]),
                                           _mm512_mul_pd(sx, _mm512_set1_pd(cam->right[i]))),
                             _mm512_set1_pd(sy * cam->up[i]));
        __m512d inv = _mm512_set1_pd(f->inv_dir[i]);
        __m512d a = _mm512_mul_pd(_mm512_sub_pd(_mm512_setzero_pd(), o[i]), inv);
        __m512d b = _mm512_mul_pd(_mm512_sub_pd(_mm512_set1_pd(cam->box[i]), o[i]), inv);
        __mmask8 swap = _mm512_cmp_pd_mask(a, b, _CMP_GT_OQ);
        __m512d a2 = _mm512_mask_blend_pd(swap, a, b), b2 = _mm512_mask_blend_pd(swap, b, a);
        lo = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(a2, lo, _CMP_GT_OQ), lo, a2);
        hi = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(b2, hi, _CMP_LT_OQ), hi, b2);
    }
    unsigned hits = _mm512_cmp_pd_mask(hi, lo, _CMP_GT_OQ);
    if (!hits)
        return 0;
    __m512d t_in = lo, t_out = hi, h = _mm512_set1_pd(f->step_phys), j = _mm512_setzero_pd();
    const __m512d half = _mm512_set1_pd(0.5), inv_step = _mm512_set1_pd(f->inv_step);
    if (f->jitter) {
        double jl[8];
        for (int l = 0; l < 8; l++)
            jl[l] = jitter_offset(px + (uint32_t)l, py);
        j = _mm512_loadu_pd(jl);
    }
    __m512d ka = ceil_fast8(_mm512_add_pd(_mm512_sub_pd(_mm512_mul_pd(t_in, inv_step), j), half));
    __m512d kb = floor_fast8(_mm512_sub_pd(_mm512_sub_pd(_mm512_mul_pd(t_out, inv_step), j), half));
    __mmask8 inside = _mm512_cmp_pd_mask(kb, ka, _CMP_GE_OQ);
    __m512d ka_front = _mm512_mul_pd(_mm512_sub_pd(_mm512_add_pd(ka, j), half), h);
    __m512d kb_back = _mm512_mul_pd(_mm512_add_pd(_mm512_add_pd(kb, j), half), h);
    __mmask8 one_cell = _mm512_cmp_pd_mask(kb, _mm512_sub_pd(ka, _mm512_set1_pd(1.0)), _CMP_EQ_OQ);
    __m512d none = _mm512_mask_blend_pd(one_cell, t_out, ka_front);
    __m512d front_end = _mm512_mask_blend_pd(inside, none, ka_front);
    __m512d back_start = _mm512_mask_blend_pd(inside, none, kb_back);
    front_end = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(front_end, t_out, _CMP_GT_OQ), front_end,
                                     t_out);
    back_start = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(back_start, t_in, _CMP_LT_OQ), back_start,
                                      t_in);
    int64_t pos[3][8], front[3][8], back[3][8];
    to_index8(f, o, d, _mm512_mul_pd(_mm512_add_pd(ka, j), h), pos);
    to_index8(f, o, d, _mm512_mul_pd(half, _mm512_add_pd(t_in, front_end)), front);
    to_index8(f, o, d, _mm512_mul_pd(half, _mm512_add_pd(back_start, t_out)), back);
    lane_terms lt;
    _mm512_storeu_pd(lt.lin, _mm512_sub_pd(front_end, t_in));
    _mm512_storeu_pd(lt.lout, _mm512_sub_pd(t_out, back_start));
    _mm512_storeu_pd(lt.ka, ka);
    _mm512_storeu_pd(lt.kb, kb);
    if (f->cover.on) {
        float t0[8], t1[8];
        cover_lanes(f, px, py, 8, t0, t1);
        __m512d f0 = _mm512_sub_pd(_mm512_mul_pd(_mm512_cvtps_pd(_mm256_loadu_ps(t0)), inv_step),
                                   j);
        __m512d f1 = _mm512_sub_pd(_mm512_mul_pd(_mm512_cvtps_pd(_mm256_loadu_ps(t1)), inv_step),
                                   j);
        _mm512_storeu_pd(lt.kf, ceil_fast8(f0));
        _mm512_storeu_pd(lt.kl, floor_fast8(f1));
    }
    lt.pos = pos[0], lt.front = front[0], lt.back = back[0];
    store_lanes(f, ray, hits, 8, &lt);
    return hits;
}

static int avx512_available(void)
{
    return vl_cpu_avx2() && vl_cpu_avx512();
}

const vl_backend vl_backend_avx512 = {
    .name = "avx512",
    .available = avx512_available,
    .vector_bits = 512,
    .chunk = {[VL_SAMPLE_TRILINEAR] = {vl_avx2_chunk_q15, sample16_q15_zpair, sample16_q15_bytes},
              [VL_SAMPLE_TRILINEAR_Q8] = {vl_avx2_chunk_q8, sample16_q8_zpair, sample16_q8_bytes}},
    .setup_ray = vl_avx2_setup_ray,
    .setup_lanes = {{8, setup8_avx512}, {4, vl_avx2_setup4}},
    .cover_brick = vl_avx2_cover_brick,
};
#endif
