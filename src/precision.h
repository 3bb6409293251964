/* The fixed-point presets: what each keeps, and what it costs. */
#ifndef VL_PRECISION_H
#define VL_PRECISION_H

/*
 * Every preset keeps sample positions in Q32 (int64) and 16-bit voxels; they differ in
 * the interpolation weights, the transfer-function table and the compositing formats.
 *
 *   preset     weights  table                    opacity, colour   transmittance, sum   products
 *   fast       Q8       1025 entries (q16 >> 6)  Q15 (uint16)      Q15 in uint32        32-bit
 *   balanced   Q15      4097 entries (q16 >> 4)  Q15 (uint16)      Q15 in uint32        32-bit
 *   high       Q15      4097 entries (q16 >> 4)  Q30 (uint32)      Q30 in uint32        64-bit
 *
 * Rounding: interpolation and compositing round to nearest in every preset (offsets in
 * vl_fixed.h). The Q15 tables raise a non-zero opacity that would round to 0 to one LSB
 * (3.05e-5), so faint tissue never vanishes; that biases opacities below 1.5e-5 per step
 * upwards, which is why the default is `high`, whose Q30 opacity keeps 1e-5 per voxel at
 * steps down to 1/64 voxel. The measured trade is in docs/accuracy.md.
 */
#define VL_FAST_WEIGHT_BITS 8
#define VL_FAST_TF_SHIFT 6
#define VL_FAST_TF_ENTRIES ((1u << (16 - VL_FAST_TF_SHIFT)) + 1)
#define VL_ONE_Q15U ((uint32_t)1 << 15)
#define VL_ROUND_NEAREST_Q15U ((uint32_t)1 << 14)

#endif
