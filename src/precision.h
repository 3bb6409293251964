/* The fixed-point presets: what each keeps, and what it costs. */
#ifndef VL_PRECISION_H
#define VL_PRECISION_H

#include "vl_fixed.h"

/*
 * Every preset keeps sample positions in Q32 (int64) and 16-bit voxels; they differ in
 * the interpolation weights, the transfer-function table and the compositing formats.
 *
 *   preset     weights  table                    opacity, colour      transmittance  colour sum  products
 *   fast       Q8       1025 entries (q16 >> 6)  Q15, colour not      Q15            Q30, exact  32-bit
 *   balanced   Q15      4097 entries (q16 >> 4)    premultiplied      Q15            Q30, exact  32-bit
 *   high       Q15      4097 entries (q16 >> 4)  Q30, premultiplied   Q30            Q30         64-bit
 *
 * Rounding: interpolation and compositing round to nearest in every preset (offsets in
 * vl_fixed.h). In the Q15 presets the colour gained at a step is the transmittance lost
 * times the colour, summed exactly, so it never exceeds 1 - T. Their tables raise a
 * non-zero opacity that would round to 0 to one LSB (3.05e-5 per step), so faint tissue
 * never vanishes, and their transmittance stops falling once a step's opacity is below
 * half an LSB of it: thin material seen through many tiny steps comes out too opaque
 * (1e-5 per voxel at 1/64-voxel steps: 0.5 instead of 0.01). The default is therefore
 * `high`, whose Q30 opacity keeps 1e-5 per voxel at steps down to 1/64 voxel. The
 * measured trade is in docs/accuracy.md.
 */
#define VL_FAST_WEIGHT_BITS 8
#define VL_FAST_TF_SHIFT 6
#define VL_FAST_TF_ENTRIES ((1u << (16 - VL_FAST_TF_SHIFT)) + 1)

#endif
