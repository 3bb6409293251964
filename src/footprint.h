/* Footprints: which pixels' rays can cross a part of the volume (for partial re-renders). */
#ifndef VL_FOOTPRINT_H
#define VL_FOOTPRINT_H

#include <stdint.h>
#include "camera.h"
#include "render.h"

/* The pixel rectangle whose rays can cross the physical box [lo, hi] (lo <= hi, inside
 * the volume's box), a pixel of margin included, clipped to the image. Returns 1 and the
 * rectangle, 0 when no pixel's ray can cross it, or -1 when the box reaches behind or
 * around a perspective eye and so may touch any pixel. */
int vl_camera_box_footprint(const vl_camera *cam, const double lo[3], const double hi[3],
                            vl_area *out);

/* The physical box a trilinear (or nearest) sample must lie in to read any voxel of
 * slices z0..z1: one voxel beyond each end along z, the whole slice in x and y, cut to
 * the volume's box [0, dims * spacing]. */
void vl_slices_sample_box(const uint32_t dims[3], const double spacing[3], uint32_t z0, uint32_t z1,
                          double lo[3], double hi[3]);

#endif
