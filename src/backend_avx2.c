/* The AVX2 backend (x86-64): chunks of samples eight at a time, rays set up four at a
 * time, the cover four blocks at a time; the same bits as the scalar backend. */
#include "backend.h"
#include "backend_x86.h"

#if VL_HAVE_AVX2
#include <immintrin.h>
#include "setup_parts.h"
#include "vl_fixed.h"

/*
 * Consecutive samples of one ray eight at once, for x86-64 CPUs with AVX2 (chosen at run
 * time). Positions p + j d stay 64-bit (four lanes); the voxels come 32 bits at a time,
 * each bringing an x-neighbour pair: from the 16-bit rows one load each (gathers
 * measured slower there), or from an 8-bit volume's z-pairs by two gathers per eight
 * samples (a pair at z and z + 1 in each lane). The weights come from the positions'
 * low 32 bits, and the seven lerps run on eight 32-bit lanes. It is the scalar sample()'s
 * integer arithmetic lane by lane, so the values are the same bits.
 */
#define AVX2 __attribute__((target("avx2"), always_inline)) static inline

/* The low 32 bits of the eight 64-bit lanes of a and b, in order. */
AVX2 __m256i low_dwords(__m256i a, __m256i b)
{
    const __m256i even = _mm256_setr_epi32(0, 2, 4, 6, 0, 2, 4, 6);
    return _mm256_blend_epi32(_mm256_permutevar8x32_epi32(a, even),
                              _mm256_permutevar8x32_epi32(b, even), 0xf0);
}

/* The padded voxel indices of the eight samples at pos, modulo 2^32, clamped to
 * last_corner: a chunk may run past the end of its ray (those samples are never
 * composited) and must still read inside the volume (the padded volume has fewer than
 * 2^31 voxels). */
AVX2 __m256i voxel_index(const vl_voxels *v, const __m256i pos[2][3])
{
    __m256i at[2];
    for (int h = 0; h < 2; h++)
        at[h] = _mm256_add_epi64(
            _mm256_srli_epi64(pos[h][0], 32),
            _mm256_add_epi64(_mm256_mul_epu32(_mm256_srli_epi64(pos[h][1], 32),
                                              _mm256_set1_epi64x((long long)v->stride_y)),
                             _mm256_mul_epu32(_mm256_srli_epi64(pos[h][2], 32),
                                              _mm256_set1_epi64x((long long)v->stride_z))));
    return _mm256_min_epu32(low_dwords(at[0], at[1]), _mm256_set1_epi32((int)v->last_corner));
}

/*
 * The same for the samples p + j d, j = base .. base + 7, with the offsets j d from the
 * table c, without 64-bit lanes: the high words of p + j d are p's plus j d's plus the
 * carry out of the low words, so the index is p's (one scalar sum), the table's jd_at[j]
 * and a stride per axis whose low words carried (f[a] holds the low words' sums).
 */
AVX2 __m256i voxel_index_shared(const vl_voxels *v, const int64_t p[3], const vl_chunk_steps *c,
                                int base, const __m256i f[3])
{
    const uint32_t stride[3] = {1, (uint32_t)v->stride_y, (uint32_t)v->stride_z};
    const __m256i sign = _mm256_set1_epi32((int)0x80000000u);
    uint32_t p_at = 0;
    for (int a = 0; a < 3; a++)
        p_at += (uint32_t)((uint64_t)p[a] >> 32) * stride[a];
    __m256i at = _mm256_add_epi32(
        _mm256_set1_epi32((int)p_at),
        _mm256_loadu_si256((const __m256i *)(const void *)(c->jd_at + base)));
    for (int a = 0; a < 3; a++) {
        /* carried where the sum is below p's low word, unsigned */
        __m256i lo = _mm256_set1_epi32((int)(uint32_t)p[a]);
        __m256i carry = _mm256_cmpgt_epi32(_mm256_xor_si256(lo, sign),
                                           _mm256_xor_si256(f[a], sign));
        at = _mm256_add_epi32(at, _mm256_and_si256(carry, _mm256_set1_epi32((int)stride[a])));
    }
    return _mm256_min_epu32(at, _mm256_set1_epi32((int)v->last_corner));
}

/* The four rows a trilinear sample reads, for the eight samples at the voxel indices
 * index: 32 bits at each (the voxel and its x-neighbour). */
AVX2 void gather_rows(const vl_voxels *v, __m256i index, __m256i rows[4])
{
    const uint16_t *q = v->q16;
    size_t sy = v->stride_y, sz = v->stride_z, off[4] = {0, sy, sz, sy + sz};
    uint32_t at[8];
    _mm256_storeu_si256((__m256i *)(void *)at, index);
    for (int r = 0; r < 4; r++) {
        uint32_t g[8];
        for (int l = 0; l < 8; l++)
            memcpy(&g[l], q + at[l] + off[r], 4);
        rows[r] = _mm256_setr_epi32((int)g[0], (int)g[1], (int)g[2], (int)g[3], (int)g[4],
                                    (int)g[5], (int)g[6], (int)g[7]);
    }
}

/* The same from an 8-bit volume's bytes: 16 bits at each (the voxel's byte and its
 * x-neighbour's), spread into gather_rows' form, each byte times 256 (its q16). */
AVX2 void gather_rows8(const vl_voxels *v, __m256i index, __m256i rows[4])
{
    const uint8_t *q = v->u8;
    size_t sy = v->stride_y, sz = v->stride_z, off[4] = {0, sy, sz, sy + sz};
    uint32_t at[8];
    _mm256_storeu_si256((__m256i *)(void *)at, index);
    const __m256i low = _mm256_set1_epi32(0xff), high = _mm256_set1_epi32(0xff00);
    for (int r = 0; r < 4; r++) {
        uint16_t g[8];
        for (int l = 0; l < 8; l++)
            memcpy(&g[l], q + at[l] + off[r], 2);
        __m256i pair = _mm256_cvtepu16_epi32(_mm_loadu_si128((const __m128i *)(const void *)g));
        rows[r] = _mm256_or_si256(_mm256_slli_epi32(_mm256_and_si256(pair, low), 8),
                                  _mm256_slli_epi32(_mm256_and_si256(pair, high), 16));
    }
}

/*
 * The same from the z-pairs (vl_voxels.zpair) for eight samples: bytes 0 1 2 3 of the
 * 32 bits at a row are voxels (x, z), (x, z + 1), (x + 1, z), (x + 1, z + 1), so two
 * gathers bring all eight voxels of eight samples (here gathers measured faster than
 * loads one by one; on the 16-bit rows, slower). pairs[r] gets row r as gather_rows has
 * it: the voxel's q16 in the low half, its x-neighbour's in the high half.
 */
AVX2 void zpair_rows(const vl_voxels *v, __m256i at, __m256i pairs[4])
{
    const int *base = (const int *)(const void *)v->zpair;
    const __m256i low = _mm256_set1_epi32(0x00ff00ff), high = _mm256_set1_epi32((int)0xff00ff00u);
    for (int y = 0; y < 2; y++) {
        __m256i row = _mm256_i32gather_epi32(base, at, 2);
        at = _mm256_add_epi32(at, _mm256_set1_epi32((int)v->stride_y));
        pairs[y] = _mm256_slli_epi32(_mm256_and_si256(row, low), 8); /* at z */
        pairs[2 + y] = _mm256_and_si256(row, high);                  /* at z + 1 */
    }
}

AVX2 __m256i lerp8(__m256i a, __m256i b, __m256i w, int q8)
{
    __m256i round = _mm256_set1_epi32(q8 ? VL_ROUND_NEAREST_Q8 : VL_ROUND_NEAREST_Q15);
    __m256i t = _mm256_add_epi32(_mm256_mullo_epi32(_mm256_sub_epi32(b, a), w), round);
    return _mm256_add_epi32(a, q8 ? _mm256_srai_epi32(t, 8) : _mm256_srai_epi32(t, 15));
}

/* zpair_rows and the four lerps along x for Q15, from the bytes: with a = 256 A and
 * b = 256 B, ((b - a) w + 2^14) >> 15 = ((B - A) w + 64) >> 7 exactly, and (B - A) w is
 * one multiply-add of the 16-bit pairs (A, B) and (-w, w), half the latency of a 32-bit
 * multiply on the chain that waits for the gathers. The same bits as lerp8. */
AVX2 void zpair_lerp_x_q15(const vl_voxels *v, __m256i at, __m256i wx, __m256i lx[4])
{
    const int *base = (const int *)(const void *)v->zpair;
    const __m256i low = _mm256_set1_epi32(0x00ff00ff), r64 = _mm256_set1_epi32(64);
    const __m256i wpair = _mm256_or_si256(
        _mm256_slli_epi32(wx, 16),
        _mm256_and_si256(_mm256_sub_epi32(_mm256_setzero_si256(), wx), _mm256_set1_epi32(0xffff)));
    for (int y = 0; y < 2; y++) {
        __m256i row = _mm256_i32gather_epi32(base, at, 2);
        at = _mm256_add_epi32(at, _mm256_set1_epi32((int)v->stride_y));
        __m256i pz0 = _mm256_and_si256(row, low);                       /* at z */
        __m256i pz1 = _mm256_and_si256(_mm256_srli_epi32(row, 8), low); /* at z + 1 */
        lx[y] = _mm256_add_epi32(
            _mm256_slli_epi32(_mm256_and_si256(row, _mm256_set1_epi32(0xff)), 8),
            _mm256_srai_epi32(_mm256_add_epi32(_mm256_madd_epi16(pz0, wpair), r64), 7));
        lx[2 + y] = _mm256_add_epi32(
            _mm256_and_si256(row, _mm256_set1_epi32(0xff00)),
            _mm256_srai_epi32(_mm256_add_epi32(_mm256_madd_epi16(pz1, wpair), r64), 7));
    }
}

/* The samples at p + j d, j = base .. base + 7, into out[0..7]; the offsets j d from the
 * table c when given (the shared direction of an orthographic view), else computed. */
AVX2 __m256i sample8_avx2(const vl_voxels *v, const int64_t p[3], const int64_t d[3],
                          const vl_chunk_steps *c, int base, int q8, vl_layout layout,
                          uint32_t *out)
{
    __m256i w[3], f[3], at;
    if (c) {
        for (int a = 0; a < 3; a++)
            f[a] = _mm256_add_epi32(
                _mm256_set1_epi32((int)(uint32_t)p[a]),
                _mm256_loadu_si256((const __m256i *)(const void *)(c->jd_lo[a] + base)));
        at = voxel_index_shared(v, p, c, base, f);
    } else {
        __m256i pos[2][3];
        for (int a = 0; a < 3; a++) {
            uint64_t u = (uint64_t)d[a], b0 = (uint64_t)base * u;
            pos[0][a] = _mm256_add_epi64(_mm256_set1_epi64x(p[a]),
                                         _mm256_setr_epi64x((long long)b0, (long long)(b0 + u),
                                                            (long long)(b0 + 2 * u),
                                                            (long long)(b0 + 3 * u)));
            pos[1][a] = _mm256_add_epi64(pos[0][a], _mm256_set1_epi64x((long long)(4 * u)));
            f[a] = low_dwords(pos[0][a], pos[1][a]);
        }
        at = voxel_index(v, pos);
    }
    for (int a = 0; a < 3; a++)
        w[a] = q8 ? _mm256_srli_epi32(f[a], 24) : _mm256_srli_epi32(f[a], VL_WEIGHT_SHIFT);
    __m256i lx[4];
    if (layout == VL_LAYOUT_ZPAIRS && !q8) {
        zpair_lerp_x_q15(v, at, w[0], lx);
    } else {
        __m256i lo16 = _mm256_set1_epi32(0xffff), g[4];
        if (layout == VL_LAYOUT_ZPAIRS)
            zpair_rows(v, at, g);
        else if (layout == VL_LAYOUT_ROWS8)
            gather_rows8(v, at, g);
        else
            gather_rows(v, at, g);
        for (int r = 0; r < 4; r++)
            lx[r] = lerp8(_mm256_and_si256(g[r], lo16), _mm256_srli_epi32(g[r], 16), w[0], q8);
    }
    __m256i val = lerp8(lerp8(lx[0], lx[1], w[1], q8), lerp8(lx[2], lx[3], w[1], q8), w[2], q8);
    _mm256_storeu_si256((__m256i *)(void *)out, val);
    return val;
}

/* The largest of eight lanes. */
AVX2 uint32_t max8(__m256i v)
{
    __m128i m = _mm_max_epu32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
    m = _mm_max_epu32(m, _mm_shuffle_epi32(m, 0x4e));
    m = _mm_max_epu32(m, _mm_shuffle_epi32(m, 0xb1));
    return (uint32_t)_mm_cvtsi128_si32(m);
}

/* VL_CHUNK samples from p on, eight at a time, and the largest value of each eight. */
AVX2 void sample_chunk_avx2(const vl_voxels *v, const int64_t p[3], const int64_t d[3],
                            const vl_chunk_steps *steps, int q8, vl_layout layout,
                            uint32_t out[VL_CHUNK], uint32_t top[VL_CHUNK / 8])
{
    /* two loops, so that each is compiled for its own kind of offsets */
    if (steps->valid && steps->d[0] == d[0] && steps->d[1] == d[1] && steps->d[2] == d[2]) {
        for (int base = 0; base < VL_CHUNK; base += 8)
            top[base / 8] = max8(sample8_avx2(v, p, d, steps, base, q8, layout, out + base));
    } else {
        for (int base = 0; base < VL_CHUNK; base += 8)
            top[base / 8] = max8(sample8_avx2(v, p, d, NULL, base, q8, layout, out + base));
    }
}

/* Out of line, so that the loops calling them need no AVX2 themselves. */
#define SAMPLE_CHUNK(NAME, Q8, LAYOUT)                                                             \
    __attribute__((target("avx2"), noinline)) void NAME(                                           \
        const vl_voxels *v, const int64_t p[3], const int64_t d[3], const vl_chunk_steps *steps,   \
        uint32_t out[VL_CHUNK], uint32_t top[VL_CHUNK / 8])                                        \
    {                                                                                              \
        sample_chunk_avx2(v, p, d, steps, Q8, LAYOUT, out, top);                                   \
    }
SAMPLE_CHUNK(vl_avx2_chunk_q15, 0, VL_LAYOUT_ROWS16)
SAMPLE_CHUNK(vl_avx2_chunk_q8, 1, VL_LAYOUT_ROWS16)
SAMPLE_CHUNK(vl_avx2_chunk_q15_zpair, 0, VL_LAYOUT_ZPAIRS)
SAMPLE_CHUNK(vl_avx2_chunk_q8_zpair, 1, VL_LAYOUT_ZPAIRS)
SAMPLE_CHUNK(vl_avx2_chunk_q15_bytes, 0, VL_LAYOUT_ROWS8)
SAMPLE_CHUNK(vl_avx2_chunk_q8_bytes, 1, VL_LAYOUT_ROWS8)

/* ---- ray set-up ------------------------------------------------------------------------ */

#define SETUP_AVX2 __attribute__((target("avx2"), always_inline)) static inline

/* to_index_q32 on the three axes at once (a fourth lane idle): the same IEEE operations
 * lane by lane, a product and sums, the clamp and the floor, so the same bits. After
 * the clamp, u 2^32 + 0.5 lies in [2^31, 2^47), where adding 2^52 to its floor leaves
 * the integer in the double's low bits. */
SETUP_AVX2 void to_index_q32_avx2(const vl_setup_frame *f, const double op[3], const double dp[3],
                                  double t, int64_t out[3])
{
    __m256d o = _mm256_setr_pd(op[0], op[1], op[2], 0), d = _mm256_setr_pd(dp[0], dp[1], dp[2], 0);
    const __m256d half = _mm256_set1_pd(0.5), magic = _mm256_set1_pd(4503599627370496.0);
    __m256d at = _mm256_add_pd(o, _mm256_mul_pd(_mm256_set1_pd(t), d));
    __m256d u = _mm256_add_pd(_mm256_mul_pd(at, _mm256_loadu_pd(f->index_inv)), half);
    u = _mm256_min_pd(_mm256_max_pd(u, half), _mm256_loadu_pd(f->index_hi));
    __m256d fl = _mm256_floor_pd(
        _mm256_add_pd(_mm256_mul_pd(u, _mm256_set1_pd(4294967296.0)), half));
    __m256i q = _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(fl, magic)),
                                 _mm256_castpd_si256(magic));
    int64_t lanes[4];
    _mm256_storeu_si256((__m256i *)(void *)lanes, q);
    memcpy(out, lanes, 3 * sizeof *out);
}

__attribute__((target("avx2"))) int vl_avx2_setup_ray(const vl_setup_frame *f, uint32_t px,
                                                      uint32_t py, vl_ray_fx *ray)
{
    return setup_ray_with(f, px, py, ray, to_index_q32_avx2, 1);
}

/* floor_fast and ceil_fast lane by lane: IEEE floor, except that floor_fast gives +0 for
 * -0 (its conversion through an integer does), which adding +0 makes so here too. */
SETUP_AVX2 __m256d floor_fast4(__m256d x)
{
    return _mm256_add_pd(_mm256_round_pd(x, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC),
                         _mm256_setzero_pd());
}

SETUP_AVX2 __m256d ceil_fast4(__m256d x)
{
    const __m256d sign = _mm256_set1_pd(-0.0);
    return _mm256_xor_pd(floor_fast4(_mm256_xor_pd(x, sign)), sign);
}

/* c ? b : a, lane by lane */
SETUP_AVX2 __m256d pick(__m256d c, __m256d a, __m256d b)
{
    return _mm256_blendv_pd(a, b, c);
}

/* to_index_q32 for four rays (lanes), on the three axes, at o + t d; o per lane, d shared. */
SETUP_AVX2 void to_index4(const vl_setup_frame *f, const __m256d o[3], const double d[3], __m256d t,
                          int64_t out[3][4])
{
    const __m256d half = _mm256_set1_pd(0.5), magic = _mm256_set1_pd(4503599627370496.0);
    for (int a = 0; a < 3; a++) {
        __m256d at = _mm256_add_pd(o[a], _mm256_mul_pd(t, _mm256_set1_pd(d[a])));
        __m256d u = _mm256_add_pd(_mm256_mul_pd(at, _mm256_set1_pd(f->inv_spacing[a])), half);
        __m256d hi = _mm256_set1_pd(f->index_hi[a]);
        u = pick(_mm256_cmp_pd(u, half, _CMP_LT_OQ), pick(_mm256_cmp_pd(u, hi, _CMP_GT_OQ), u, hi),
                 half);
        __m256d f = floor_fast4(
            _mm256_add_pd(_mm256_mul_pd(u, _mm256_set1_pd(4294967296.0)), half));
        __m256i q = _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(f, magic)),
                                     _mm256_castpd_si256(magic));
        _mm256_storeu_si256((__m256i *)(void *)out[a], q);
    }
}

/*
 * setup_ray_with for the four pixels px .. px + 3 of row py of an orthographic view whose
 * direction has no zero component (a frame with lanes_ok): one pixel per lane, the same IEEE
 * operations in the same order, so the same bits (the compare-and-select steps are
 * the scalar code's conditionals, NaN included). Returns a bit per pixel whose ray hits.
 */
__attribute__((target("avx2"))) unsigned vl_avx2_setup4(const vl_setup_frame *f, uint32_t px,
                                                        uint32_t py, vl_ray_fx *const ray[])
{
    const vl_camera *cam = &f->cam;
    const double *d = cam->forward;
    __m256d pxd = _mm256_add_pd(_mm256_set1_pd((double)px), _mm256_setr_pd(0, 1, 2, 3));
    __m256d sx = _mm256_mul_pd(
        _mm256_sub_pd(_mm256_add_pd(pxd, _mm256_set1_pd(0.5)), _mm256_set1_pd(0.5 * cam->width)),
        _mm256_set1_pd(cam->pixel));
    double sy = (0.5 * cam->height - (double)py - 0.5) * cam->pixel;
    __m256d o[3], lo = _mm256_set1_pd(cam->t_min), hi = _mm256_set1_pd(HUGE_VAL);
    for (int i = 0; i < 3; i++) {
        o[i] = _mm256_add_pd(_mm256_add_pd(_mm256_set1_pd(cam->eye[i]),
                                           _mm256_mul_pd(sx, _mm256_set1_pd(cam->right[i]))),
                             _mm256_set1_pd(sy * cam->up[i]));
        __m256d inv = _mm256_set1_pd(f->inv_dir[i]);
        __m256d a = _mm256_mul_pd(_mm256_sub_pd(_mm256_setzero_pd(), o[i]), inv);
        __m256d b = _mm256_mul_pd(_mm256_sub_pd(_mm256_set1_pd(cam->box[i]), o[i]), inv);
        __m256d swap = _mm256_cmp_pd(a, b, _CMP_GT_OQ), a2 = pick(swap, a, b),
                b2 = pick(swap, b, a);
        lo = pick(_mm256_cmp_pd(a2, lo, _CMP_GT_OQ), lo, a2);
        hi = pick(_mm256_cmp_pd(b2, hi, _CMP_LT_OQ), hi, b2);
    }
    unsigned hits = (unsigned)_mm256_movemask_pd(_mm256_cmp_pd(hi, lo, _CMP_GT_OQ));
    if (!hits)
        return 0;
    __m256d t_in = lo, t_out = hi, h = _mm256_set1_pd(f->step_phys), j = _mm256_setzero_pd();
    const __m256d half = _mm256_set1_pd(0.5), inv_step = _mm256_set1_pd(f->inv_step);
    if (f->jitter)
        j = _mm256_setr_pd(jitter_offset(px, py), jitter_offset(px + 1, py),
                           jitter_offset(px + 2, py), jitter_offset(px + 3, py));
    __m256d ka = ceil_fast4(_mm256_add_pd(_mm256_sub_pd(_mm256_mul_pd(t_in, inv_step), j), half));
    __m256d kb = floor_fast4(_mm256_sub_pd(_mm256_sub_pd(_mm256_mul_pd(t_out, inv_step), j), half));
    __m256d inside = _mm256_cmp_pd(kb, ka, _CMP_GE_OQ);
    __m256d ka_front = _mm256_mul_pd(_mm256_sub_pd(_mm256_add_pd(ka, j), half), h);
    __m256d kb_back = _mm256_mul_pd(_mm256_add_pd(_mm256_add_pd(kb, j), half), h);
    __m256d one_cell = _mm256_cmp_pd(kb, _mm256_sub_pd(ka, _mm256_set1_pd(1.0)), _CMP_EQ_OQ);
    __m256d none = pick(one_cell, t_out, ka_front);
    __m256d front_end = pick(inside, none, ka_front), back_start = pick(inside, none, kb_back);
    front_end = pick(_mm256_cmp_pd(front_end, t_out, _CMP_GT_OQ), front_end, t_out);
    back_start = pick(_mm256_cmp_pd(back_start, t_in, _CMP_LT_OQ), back_start, t_in);
    int64_t pos[3][4], front[3][4], back[3][4];
    to_index4(f, o, d, _mm256_mul_pd(_mm256_add_pd(ka, j), h), pos);
    to_index4(f, o, d, _mm256_mul_pd(half, _mm256_add_pd(t_in, front_end)), front);
    to_index4(f, o, d, _mm256_mul_pd(half, _mm256_add_pd(back_start, t_out)), back);
    lane_terms lt;
    _mm256_storeu_pd(lt.lin, _mm256_sub_pd(front_end, t_in));
    _mm256_storeu_pd(lt.lout, _mm256_sub_pd(t_out, back_start));
    _mm256_storeu_pd(lt.ka, ka);
    _mm256_storeu_pd(lt.kb, kb);
    if (f->cover.on) {
        /* cover_shells lane by lane */
        float t0[4], t1[4];
        cover_lanes(f, px, py, 4, t0, t1);
        __m256d f0 = _mm256_sub_pd(_mm256_mul_pd(_mm256_cvtps_pd(_mm_loadu_ps(t0)), inv_step), j);
        __m256d f1 = _mm256_sub_pd(_mm256_mul_pd(_mm256_cvtps_pd(_mm_loadu_ps(t1)), inv_step), j);
        _mm256_storeu_pd(lt.kf, ceil_fast4(f0));
        _mm256_storeu_pd(lt.kl, floor_fast4(f1));
    }
    lt.pos = pos[0], lt.front = front[0], lt.back = back[0];
    store_lanes(f, ray, hits, 4, &lt);
    return hits;
}

/* ---- the cover --------------------------------------------------------------------------- */

/* The same four blocks at a time, the same operations lane by lane (so the same cover),
 * on aligned groups of four (lanes outside i0 .. i1 change nothing). A sparse view's
 * cover takes in some 170 K brick-block pairs a frame. */
__attribute__((target("avx2"))) void vl_avx2_cover_brick(vl_cover_block *cover, uint32_t stride,
                                                         const vl_cover_brick *b)
{
    const __m256d reach = _mm256_set1_pd(b->reach), depth = _mm256_set1_pd(b->depth);
    const __m256d slack = _mm256_set1_pd(b->slack), inf = _mm256_set1_pd(HUGE_VAL);
    const __m256d lane = _mm256_setr_pd(0, 1, 2, 3), last = _mm256_set1_pd((double)(b->i1 - b->i0));
    __m256d di[3], h[3];
    for (int a = 0; a < 3; a++) {
        di[a] = _mm256_set1_pd(b->di[a]);
        h[a] = _mm256_set1_pd(b->h_f[a]);
    }
    for (uint32_t j = b->j0; j <= b->j1; j++) {
        vl_cover_block *c = cover + (size_t)j * stride;
        double kj = (double)(j - b->j0);
        __m256d g0[3];
        for (int a = 0; a < 3; a++)
            g0[a] = _mm256_set1_pd(b->g00[a] + kj * b->dj[a]);
        for (uint32_t i = b->i0 & ~3u; i <= b->i1; i += 4) {
            __m256d ki = _mm256_add_pd(_mm256_set1_pd((double)i - (double)b->i0), lane);
            __m256d lo = _mm256_sub_pd(_mm256_setzero_pd(), reach), hi = reach;
            for (int a = 0; a < 3; a++) {
                __m256d g = _mm256_add_pd(g0[a], _mm256_mul_pd(ki, di[a]));
                lo = _mm256_max_pd(lo, _mm256_sub_pd(g, h[a]));
                hi = _mm256_min_pd(hi, _mm256_add_pd(g, h[a]));
            }
            __m256d in_row = _mm256_and_pd(_mm256_cmp_pd(ki, _mm256_setzero_pd(), _CMP_GE_OQ),
                                           _mm256_cmp_pd(ki, last, _CMP_LE_OQ));
            __m256d meets = _mm256_and_pd(in_row, _mm256_cmp_pd(lo, hi, _CMP_LE_OQ));
            __m128 t0 = _mm256_cvtpd_ps(
                _mm256_blendv_pd(inf, _mm256_sub_pd(_mm256_add_pd(depth, lo), slack), meets));
            __m128 t1 = _mm256_cvtpd_ps(
                _mm256_blendv_pd(_mm256_sub_pd(_mm256_setzero_pd(), inf),
                                 _mm256_add_pd(_mm256_add_pd(depth, hi), slack), meets));
            /* blocks i .. i + 3 as t0 t1 pairs (rows have whole groups of four) */
            __m256 v = _mm256_set_m128(_mm_unpackhi_ps(t0, t1), _mm_unpacklo_ps(t0, t1));
            float *at = &c[i].t0;
            __m256 old = _mm256_loadu_ps(at);
            _mm256_storeu_ps(at,
                             _mm256_blend_ps(_mm256_min_ps(v, old), _mm256_max_ps(v, old), 0xaa));
        }
    }
}

static int avx2_available(void)
{
    return vl_cpu_avx2();
}

const vl_backend vl_backend_avx2 = {
    .name = "avx2",
    .available = avx2_available,
    .vector_bits = 256,
    .chunk = {[VL_SAMPLE_TRILINEAR] = {vl_avx2_chunk_q15, vl_avx2_chunk_q15_zpair,
                                       vl_avx2_chunk_q15_bytes},
              [VL_SAMPLE_TRILINEAR_Q8] = {vl_avx2_chunk_q8, vl_avx2_chunk_q8_zpair,
                                          vl_avx2_chunk_q8_bytes}},
    .setup_ray = vl_avx2_setup_ray,
    .setup_lanes = {{4, vl_avx2_setup4}},
    .cover_brick = vl_avx2_cover_brick,
};
#endif
