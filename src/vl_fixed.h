/* Fixed-point formats of the per-sample path, and every rounding offset in one place. */
#ifndef VL_FIXED_H
#define VL_FIXED_H

#include <stdint.h>

/*
 * Formats (the suffix of a name says which one it holds):
 *   _q32  int64, 32 fraction bits: sample positions in padded voxel-index space
 *   _q30  uint32, 30 fraction bits: per-step opacity, premultiplied colour,
 *         transmittance and accumulated colour (1.0 = VL_ONE_Q30; max 3.99)
 *   _q16  voxel values after the volume's value map (0..65535), lengths in voxels
 *   _q15  interpolation weights (0..32767 stands for [0, 1))
 *   _q40  uint64, 40 fraction bits: extinction per voxel length (tiny ones stay exact)
 */
#define VL_ONE_Q30 ((uint32_t)1 << 30)
#define VL_ONE_Q16 ((uint32_t)1 << 16)
#define VL_ONE_Q15 ((int32_t)1 << 15)
#define VL_ONE_Q15U ((uint32_t)1 << 15) /* the Q15 presets' opacity and transmittance */

/* Rounding offsets: "nearest" adds half an LSB of the format being shifted away. */
#define VL_ROUND_NEAREST_Q30 ((uint64_t)1 << 29)
#define VL_ROUND_NEAREST_Q15 ((int32_t)1 << 14)
#define VL_ROUND_NEAREST_Q32 ((int64_t)1 << 31)
#define VL_ROUND_NEAREST_Q15U ((uint32_t)1 << 14)
#define VL_ROUND_NEAREST_Q8 ((int32_t)1 << 7) /* the fast preset's Q8 weights */

/* Weight of a Q32 position: its fraction reduced to Q15 (truncated: the position
 * itself already carries 32 fraction bits, so the truncation bias is 2^-16 voxel). */
#define VL_WEIGHT_SHIFT (32 - 15)

/* Extinction that stands for "opaque in one step, whatever the step" (opacity 1);
 * finite extinctions are capped below it at 2^23 per voxel. */
#define VL_RHO_OPAQUE_Q40 UINT64_MAX
#define VL_RHO_MAX_Q40 ((uint64_t)1 << 63)

/* a*b in Q30, rounded to nearest. a, b <= 4.0 in Q30 never overflow 64 bits. */
static inline uint32_t vl_mul_q30(uint32_t a, uint32_t b)
{
    return (uint32_t)(((uint64_t)a * b + VL_ROUND_NEAREST_Q30) >> 30);
}

/* Linear interpolation of two 16-bit values with a Q15 weight, rounded to nearest.
 * |b - a| < 2^16 and w < 2^15 keep the product inside 32 bits. */
static inline int32_t vl_lerp_q15(int32_t a, int32_t b, int32_t w_q15)
{
    return a + (((b - a) * w_q15 + VL_ROUND_NEAREST_Q15) >> 15);
}

/* 1 - exp(-x) in Q30 for an optical depth x in Q30, integer only (used for the
 * partial segments at the ends of each ray). Accurate to a few Q30 LSB. */
uint32_t vl_one_minus_exp_q30(uint64_t x_q30);

/* Opacity of a segment of length len_q16 (voxels, < 2^26) with extinction rho_q40. */
uint32_t vl_segment_alpha_q30(uint64_t rho_q40, uint32_t len_q16);

#endif
