/* Internal: one sample of the volume in C, integer only (trilinear in Q15 or Q8 weights,
 * or nearest), from the 16-bit voxels, an 8-bit volume's bytes or its z-pairs. The loops inline it;
 * the backends' chunk samplers give the same bits. */
#ifndef VL_SAMPLE_H
#define VL_SAMPLE_H

#include "raycast.h"
#include "vl_fixed.h"

#ifndef ALWAYS_INLINE
#define ALWAYS_INLINE static inline __attribute__((always_inline))
#endif

ALWAYS_INLINE int32_t lerp_q8(int32_t a, int32_t b, int32_t w_q8)
{
    return a + (((b - a) * w_q8 + VL_ROUND_NEAREST_Q8) >> 8);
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
        return vl_voxels_q16(v, ix + iy * v->stride_y + iz * v->stride_z);
    }
    size_t ix = (size_t)(p[0] >> 32), iy = (size_t)(p[1] >> 32), iz = (size_t)(p[2] >> 32);
    size_t i = ix + iy * v->stride_y + iz * v->stride_z, sy = v->stride_y, sz = v->stride_z;
    /* one test of the width per sample (the same for the whole frame, so predicted), then
     * the eight voxels from the bytes as q16 (byte times 256) or from the 16-bit rows */
    if (v->u8) {
        const uint8_t *a = v->u8 + i, *b = a + sz;
        const int32_t c0[4] = {a[0] << 8, a[1] << 8, a[sy] << 8, a[sy + 1] << 8};
        const int32_t c1[4] = {b[0] << 8, b[1] << 8, b[sy] << 8, b[sy + 1] << 8};
        return trilinear(c0, c1, p, s);
    }
    const uint16_t *a = v->q16 + i, *b = a + sz;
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
    int64_t ax = d[0] < 0 ? -d[0] : d[0], ay = d[1] < 0 ? -d[1] : d[1],
            az = d[2] < 0 ? -d[2] : d[2];
    return 4 * ax < 3 * (ay > az ? ay : az);
}

/* sample() for trilinear samplers, reading an 8-bit volume's z-pairs where it has them
 * and a ray with step d reads them (the same bytes: a q16 there is its byte times 256).
 * A partial segment's sample is then read from the lines the chunks around it read, not
 * from the bytes the SIMD sampler leaves cold: its first load was a cache miss per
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

#endif
