/* The NEON sample path (aarch64, armhf): a chunk's trilinear samples four lanes at a time,
 * in integer NEON only (tools/check-integer-only.sh disassembles this file's object). */
#include "backend.h"
#include "backend_neon.h"

#if VL_HAVE_NEON && !defined(__ARM_NEON)
#error "src/backend_neon.c needs NEON code generation (-mfpu=neon on 32-bit ARM)"
#endif

/* VL_NEON_RUNTIME: a 32-bit build whose baseline lacks NEON; this file alone is built for
 * it, and it runs only once the program has found NEON in the CPU. */
#if VL_HAVE_NEON && (defined(__aarch64__) || !defined(VL_NEON_RUNTIME))
static int neon_on = 1;
#else
static int neon_on = 0;
#endif

int vl_neon_available(void)
{
    return VL_HAVE_NEON && neon_on;
}

void vl_neon_set_available(int has_neon)
{
    neon_on = has_neon != 0;
}

#if VL_HAVE_NEON
#include <arm_neon.h>
#include <string.h>
#include "vl_fixed.h"

#define ALWAYS_INLINE static inline __attribute__((always_inline))

/* 32 bits at byte offset off from a voxel: the voxel and its x-neighbour (any alignment). */
ALWAYS_INLINE uint32_t pair_at(const uint8_t *voxel, size_t off)
{
    uint32_t w;
    memcpy(&w, voxel + off, sizeof w);
    return w;
}

/* The four rows that trilinear samples read (at z: y, y + 1; at z + 1: y, y + 1), for
 * four samples at indices at of voxels `size` bytes each (2, or 1 for an 8-bit volume's
 * bytes) from q; off holds the rows' byte offsets. Each lane's voxel address is found
 * once and the rows are read at offsets from it. */
ALWAYS_INLINE void rows4(const uint8_t *q, size_t size, uint32x4_t at, const size_t off[4],
                         uint32x4_t row[4])
{
    const uint8_t *v0 = q + size * vgetq_lane_u32(at, 0);
    const uint8_t *v1 = q + size * vgetq_lane_u32(at, 1);
    const uint8_t *v2 = q + size * vgetq_lane_u32(at, 2);
    const uint8_t *v3 = q + size * vgetq_lane_u32(at, 3);
    /* written out: a loop over the rows is left rolled, through the stack */
#define VL_NEON_ROW(r)                                                                             \
    row[r] = vsetq_lane_u32(                                                                       \
        pair_at(v3, off[r]),                                                                       \
        vsetq_lane_u32(pair_at(v2, off[r]),                                                        \
                       vsetq_lane_u32(pair_at(v1, off[r]), vdupq_n_u32(pair_at(v0, off[r])), 1),   \
                       2),                                                                         \
        3)
    VL_NEON_ROW(0);
    VL_NEON_ROW(1);
    VL_NEON_ROW(2);
    VL_NEON_ROW(3);
#undef VL_NEON_ROW
}

/* vl_lerp_q15 (or the Q8 lerp) on four lanes: a + round((b - a) w / 2^bits). The product
 * fits in 32 bits (|b - a| < 2^16, w < 2^15) and the rounding shift adds 2^(bits - 1)
 * before the arithmetic shift, as the scalar rounding does. */
ALWAYS_INLINE int32x4_t lerp4(int32x4_t a, int32x4_t b, int32x4_t w, int q8)
{
    int32x4_t prod = vmulq_s32(vsubq_s32(b, a), w);
    return q8 ? vrsraq_n_s32(a, prod, 8) : vrsraq_n_s32(a, prod, 15);
}

/* The lerp along x of a row: each lane holds the voxel (low half) and its x-neighbour. */
ALWAYS_INLINE int32x4_t lerp_row4(uint32x4_t row, int32x4_t w, int q8)
{
    int32x4_t a = vreinterpretq_s32_u32(vandq_u32(row, vdupq_n_u32(0xffff)));
    int32x4_t b = vreinterpretq_s32_u32(vshrq_n_u32(row, 16));
    return lerp4(a, b, w, q8);
}

/* Rows of bytes as rows4 reads them (the voxel's byte and its x-neighbour's the low two
 * of each lane, the rest past them) in 16-bit rows' form, each byte times 256 (its q16). */
ALWAYS_INLINE uint32x4_t widen_row4(uint32x4_t row)
{
    uint32x4_t a = vshlq_n_u32(vandq_u32(row, vdupq_n_u32(0xff)), 8);
    return vorrq_u32(a, vshlq_n_u32(vandq_u32(row, vdupq_n_u32(0xff00)), 16));
}

/* Four samples at clamped indices at_v with positions' low words f: sample()'s trilinear,
 * from the bytes of an 8-bit volume or the 16-bit rows (bytes: constant per sampler). */
ALWAYS_INLINE uint32x4_t trilinear4(const vl_voxels *v, uint32x4_t at_v, const uint32x4_t f[3],
                                    int q8, int bytes)
{
    int32x4_t w[3];
    for (int a = 0; a < 3; a++)
        w[a] = vreinterpretq_s32_u32(q8 ? vshrq_n_u32(f[a], 24)
                                        : vshrq_n_u32(f[a], VL_WEIGHT_SHIFT));
    size_t size = bytes ? 1 : 2, sy = v->stride_y * size, sz = v->stride_z * size;
    const size_t off[4] = {0, sy, sz, sz + sy};
    uint32x4_t row[4];
    if (bytes) {
        rows4(v->u8, 1, at_v, off, row);
        for (int r = 0; r < 4; r++)
            row[r] = widen_row4(row[r]);
    } else {
        rows4((const uint8_t *)(const void *)v->q16, 2, at_v, off, row);
    }
    int32x4_t a0 = lerp_row4(row[0], w[0], q8), a1 = lerp_row4(row[1], w[0], q8);
    int32x4_t b0 = lerp_row4(row[2], w[0], q8), b1 = lerp_row4(row[3], w[0], q8);
    int32x4_t val = lerp4(lerp4(a0, a1, w[1], q8), lerp4(b0, b1, w[1], q8), w[2], q8);
    return vreinterpretq_u32_s32(val);
}

/* The largest of four lanes. */
ALWAYS_INLINE uint32_t max4(uint32x4_t x)
{
#if defined(__aarch64__)
    return vmaxvq_u32(x);
#else
    uint32x2_t m = vpmax_u32(vget_low_u32(x), vget_high_u32(x));
    return vget_lane_u32(vpmax_u32(m, m), 0);
#endif
}

/*
 * The chunk from the shared table: the voxel offset of p + j d modulo 2^32 is p's (one
 * scalar sum), the table's jd_at[j], and a stride per axis whose low words carried (the
 * same reasoning as the AVX2 sampler's voxel_index_shared).
 */
ALWAYS_INLINE void chunk_shared(const vl_voxels *v, const int64_t p[3], const vl_chunk_steps *c,
                                int q8, int bytes, uint32_t out[VL_CHUNK])
{
    const uint32_t stride[3] = {1, (uint32_t)v->stride_y, (uint32_t)v->stride_z};
    uint32_t p_at = 0;
    uint32x4_t lo[3];
    for (int a = 0; a < 3; a++) {
        p_at += (uint32_t)((uint64_t)p[a] >> 32) * stride[a];
        lo[a] = vdupq_n_u32((uint32_t)p[a]);
    }
    const uint32x4_t last = vdupq_n_u32(v->last_corner);
    for (int base = 0; base < VL_CHUNK; base += 4) {
        uint32x4_t at = vaddq_u32(vdupq_n_u32(p_at), vld1q_u32(c->jd_at + base)), f[3];
        for (int a = 0; a < 3; a++) {
            f[a] = vaddq_u32(lo[a], vld1q_u32(c->jd_lo[a] + base));
            /* a carry lane is all ones (-1): subtracting it times the stride adds it */
            at = vmlsq_n_u32(at, vcltq_u32(f[a], lo[a]), stride[a]);
        }
        vst1q_u32(out + base, trilinear4(v, vminq_u32(at, last), f, q8, bytes));
    }
}

/* The chunk for any direction: positions in 64-bit lanes, two per vector. */
ALWAYS_INLINE void chunk_any(const vl_voxels *v, const int64_t p[3], const int64_t d[3], int q8,
                             int bytes, uint32_t out[VL_CHUNK])
{
    uint64x2_t pos[3], d2[3];
    for (int a = 0; a < 3; a++) {
        uint64_t p0 = (uint64_t)p[a], u = (uint64_t)d[a];
        pos[a] = vcombine_u64(vcreate_u64(p0), vcreate_u64(p0 + u));
        d2[a] = vdupq_n_u64(2 * u);
    }
    const uint32x4_t last = vdupq_n_u32(v->last_corner);
    for (int base = 0; base < VL_CHUNK; base += 4) {
        uint32x4_t f[3], hi[3];
        for (int a = 0; a < 3; a++) {
            uint64x2_t next = vaddq_u64(pos[a], d2[a]);
            f[a] = vcombine_u32(vmovn_u64(pos[a]), vmovn_u64(next));
            hi[a] = vcombine_u32(vshrn_n_u64(pos[a], 32), vshrn_n_u64(next, 32));
            pos[a] = vaddq_u64(next, d2[a]);
        }
        uint32x4_t at = vmlaq_n_u32(vmlaq_n_u32(hi[0], hi[1], (uint32_t)v->stride_y), hi[2],
                                    (uint32_t)v->stride_z);
        vst1q_u32(out + base, trilinear4(v, vminq_u32(at, last), f, q8, bytes));
    }
}

ALWAYS_INLINE void sample_chunk(const vl_voxels *v, const int64_t p[3], const int64_t d[3],
                                const vl_chunk_steps *steps, int q8, int bytes,
                                uint32_t out[VL_CHUNK], uint32_t top[VL_CHUNK / 8])
{
    /* two calls, so that each is compiled for its own kind of offsets */
    if (steps->valid && steps->d[0] == d[0] && steps->d[1] == d[1] && steps->d[2] == d[2])
        chunk_shared(v, p, steps, q8, bytes, out);
    else
        chunk_any(v, p, d, q8, bytes, out);
    for (int h = 0; h < VL_CHUNK / 8; h++)
        top[h] = max4(vmaxq_u32(vld1q_u32(out + 8 * h), vld1q_u32(out + 8 * h + 4)));
}

_Static_assert(VL_CHUNK % 8 == 0, "a chunk is whole eights of samples");

void vl_neon_sample_chunk_q15(const vl_voxels *v, const int64_t p[3], const int64_t d[3],
                              const vl_chunk_steps *steps, uint32_t out[VL_CHUNK],
                              uint32_t top[VL_CHUNK / 8])
{
    sample_chunk(v, p, d, steps, 0, 0, out, top);
}

void vl_neon_sample_chunk_q8(const vl_voxels *v, const int64_t p[3], const int64_t d[3],
                             const vl_chunk_steps *steps, uint32_t out[VL_CHUNK],
                             uint32_t top[VL_CHUNK / 8])
{
    sample_chunk(v, p, d, steps, 1, 0, out, top);
}

void vl_neon_sample_chunk_q15_bytes(const vl_voxels *v, const int64_t p[3], const int64_t d[3],
                                    const vl_chunk_steps *steps, uint32_t out[VL_CHUNK],
                                    uint32_t top[VL_CHUNK / 8])
{
    sample_chunk(v, p, d, steps, 0, 1, out, top);
}

void vl_neon_sample_chunk_q8_bytes(const vl_voxels *v, const int64_t p[3], const int64_t d[3],
                                   const vl_chunk_steps *steps, uint32_t out[VL_CHUNK],
                                   uint32_t top[VL_CHUNK / 8])
{
    sample_chunk(v, p, d, steps, 1, 1, out, top);
}
/* The table (backend.h): the chunk samplers; set-up and cover as the scalar backend's.
 * The z-pair slot takes the bytes sampler: the z-pairs are made only on CPUs with
 * gathers, and the bytes hold the same values. */
const vl_backend vl_backend_neon = {
    .name = "neon",
    .available = vl_neon_available,
    .vector_bits = 128,
    .chunk = {[VL_SAMPLE_TRILINEAR] = {vl_neon_sample_chunk_q15, vl_neon_sample_chunk_q15_bytes,
                                       vl_neon_sample_chunk_q15_bytes},
              [VL_SAMPLE_TRILINEAR_Q8] = {vl_neon_sample_chunk_q8, vl_neon_sample_chunk_q8_bytes,
                                          vl_neon_sample_chunk_q8_bytes}},
    .setup_ray = vl_scalar_setup_ray,
    .cover_brick = vl_scalar_cover_brick,
};
#endif
