/* The limits the readers, the core and the tools agree on: one place, so a value the
 * reader accepts is one the core can render and the reference can integrate. */
#ifndef VL_LIMITS_H
#define VL_LIMITS_H

#include <stdint.h>

/* ---- sizes ---- */

/* Voxels per axis, and the padded voxel count the core's volume may hold: one voxel of
 * padding on each side, each z plane rounded up by less than VL_PLANE_PAD_MAX voxels for
 * cache alignment (src/volume.c, plane_stride). */
#define VL_MAX_DIM 16384u
#define VL_MAX_PADDED_VOXELS ((uint64_t)1 << 31)
#define VL_PLANE_PAD_MAX 2048u
/* Rendered image side (render.width, render.height, the renderer's maximum). */
#define VL_MAX_IMAGE_SIDE 16384u

/* An upper bound on the core's padded voxel count for dims, exact to within the plane
 * rounding: a reader that keeps this within VL_MAX_PADDED_VOXELS never hands the core a
 * volume it refuses. Each factor is at most 2^14 + 2, so no product overflows. */
static inline uint64_t vl_limits_padded_voxels(const uint32_t dims[3])
{
    uint64_t plane = ((uint64_t)dims[0] + 2) * ((uint64_t)dims[1] + 2) + VL_PLANE_PAD_MAX;
    return plane * ((uint64_t)dims[2] + 2);
}

/* ---- numbers: the ranges in which every computation they feed stays finite ---- */

/* Physical units per voxel. With at most 2^14 voxels a side the box stays below 2e13, its
 * diagonal squared below 1e27. */
#define VL_SPACING_MIN 1e-9
#define VL_SPACING_MAX 1e9
/* Largest over smallest spacing: a step is a fraction of the smallest, so this bounds the
 * samples along the longest axis (2^14 voxels x 1e3 x 1024 samples a voxel). */
#define VL_SPACING_RATIO_MAX 1e3
/* Any value in data units: transfer point values, the intercept, and slope x stored +
 * intercept over the volume's range. Differences of two such values stay finite. */
#define VL_DATA_ABS_MAX 1e38
#define VL_SLOPE_MIN 1e-30
#define VL_SLOPE_MAX 1e30
/* transfer.unit, voxels: the opacity's reference distance (ratios to the step stay in
 * 2^-20..2^30, so extinction times step neither overflows nor vanishes). */
#define VL_UNIT_VOX_MIN (1.0 / 1024)
#define VL_UNIT_VOX_MAX 1e6
/* camera.azimuth, elevation, roll, degrees: beyond this a double holds no fraction of a
 * degree worth steering. */
#define VL_ANGLE_MAX_DEG 1e6
/* camera.fov, degrees: below the minimum the fitted distance would leave double range. */
#define VL_FOV_MIN_DEG 1e-3
/* camera.pixel_size, voxels per pixel. */
#define VL_PIXEL_VOX_MIN 1e-6
#define VL_PIXEL_VOX_MAX 1e6
/* camera.distance, in diameters of the volume's box: farther, the volume is far smaller
 * than one pixel at the smallest fov. */
#define VL_DISTANCE_MAX_DIAMETERS 1e6

#endif
