/* The volume: voxels quantised to 16 bits by an exact value map (8-bit data kept as bytes),
 * taking slices one at a time. */
#ifndef VL_VOLUME_H
#define VL_VOLUME_H

#include <stdint.h>
#include <stddef.h>
#include "vl_types.h"

/*
 * Data value = offset + scale * q, for q = 0..65535. For integer data whose range
 * fits in 16 bits the scale is a power of two (exact); otherwise the range is
 * spread linearly over 0..65535. Samples outside the map clamp (and are counted).
 */
typedef struct {
    double offset;
    double scale;
    int shift; /* >= 0: q = (v - offset) << shift exactly; -1: generic rounding */
} vl_value_map;

/* The map for data known to lie in [lo, hi] (for a file: its min and max). */
vl_value_map vl_value_map_for_range(vl_sample_type type, double lo, double hi);
/* The map for a stream of this type before any data are seen: the type's full range. */
vl_value_map vl_value_map_for_type(vl_sample_type type);

typedef struct {
    uint64_t slices_received;
    uint64_t slices_dropped;  /* wrong size, z out of range, sequence gaps */
    uint64_t samples_clamped; /* outside the value map */
} vl_volume_counters;

typedef struct vl_volume vl_volume;

int vl_volume_create(vl_volume **out, const uint32_t dims[3], const double spacing[3],
                     vl_value_map map);
void vl_volume_destroy(vl_volume *v);

/* Stores slice z (dims[0]*dims[1] samples of `type`, host byte order, x fastest).
 * seq is the source's sequence number (gaps are counted as drops). */
int vl_volume_put_slice(vl_volume *v, uint32_t z, const void *pixels, vl_sample_type type,
                        uint64_t seq);
/* Stores a whole volume (dims[2] slices). */
int vl_volume_put_all(vl_volume *v, const void *samples, vl_sample_type type);

const uint32_t *vl_volume_dims(const vl_volume *v);
const double *vl_volume_spacing(const vl_volume *v);
vl_value_map vl_volume_map(const vl_volume *v);
vl_volume_counters vl_volume_get_counters(const vl_volume *v);
/* Generation of slice z: bumped every time the slice is written (0 = never written). */
uint64_t vl_volume_slice_generation(const vl_volume *v, uint32_t z);

/* The padded voxel array the sample loops read: (dims + 2) on each axis, the border
 * replicating the edge voxels, so clamping to the edge costs nothing per sample. Planes
 * are stride_z voxels apart, which can be a little more than a plane (see volume.c).
 * A volume of 8-bit values (every q16 a multiple of 256: a value map with shift >= 8) is
 * kept one byte per voxel in u8 (q16 is then NULL; the voxel's q16 is its byte times
 * 256); any other in q16 (u8 NULL). Read a voxel through vl_voxels_q16, which serves both.
 * On a CPU with the gathering SIMD sampler an 8-bit volume may also have zpair, indexed
 * like the voxels: voxel (x, y, z)'s byte, and above it that of (x, y, z + 1), so one
 * 32-bit load brings the four voxels of a row pair a trilinear sample reads (x and x + 1
 * at z and z + 1), and two loads all eight. */
typedef struct {
    const uint16_t *q16;       /* points at padded voxel (0, 0, 0); NULL for 8-bit values */
    const uint8_t *u8;         /* the same for 8-bit values, else NULL */
    const uint16_t *zpair;     /* NULL when there is none */
    size_t stride_y, stride_z; /* in voxels */
    uint32_t last_corner;      /* the largest index whose trilinear reads stay inside */
    uint32_t dims[3];          /* unpadded */
} vl_voxels;

/* The q16 value of padded voxel i (an index as stride_y and stride_z make them): the one
 * accessor for code outside the samplers, right for both widths. */
static inline uint32_t vl_voxels_q16(const vl_voxels *v, size_t i)
{
    return v->u8 ? (uint32_t)v->u8[i] << 8 : v->q16[i];
}

/* The bytes the volume keeps (padded voxels, any z-pairs, the bricks, the slice
 * generations), in all and per voxel of the data (dims[0] dims[1] dims[2]). */
double vl_volume_bytes_per_voxel(const vl_volume *v);
size_t vl_volume_resident_bytes(const vl_volume *v);

/* Drops (on = 0) or builds again (on = 1, where the CPU reads them) an 8-bit volume's
 * z-pairs: two bytes a voxel that buy a few per cent of sampling time. Returns 0, or
 * VL_ERR_NOMEM (the volume is then left without them). */
int vl_volume_set_zpairs(vl_volume *v, int on);
vl_voxels vl_volume_voxels(const vl_volume *v);

/* Bricks for empty-space skipping: brick (i, j, k) covers padded voxels [8i, 8i + 8] on
 * each axis (one voxel of overlap, the neighbour trilinear reads), so a sample whose
 * padded floor index lies in the brick reads only voxels inside it. Minimum and maximum
 * are kept up to date slice by slice: writing slice z recomputes only its bricks. */
#define VL_BRICK_SHIFT 3
typedef struct {
    const uint16_t *min_q16, *max_q16;
    uint32_t n[3]; /* bricks per axis */
} vl_bricks;
vl_bricks vl_volume_bricks(const vl_volume *v);

#endif
