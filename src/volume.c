/* The volume: quantised voxels in a padded array (bytes for 8-bit values, else 16 bits),
 * written one slice at a time. */
#include <string.h>
#include <math.h>
#include "volume.h"
#include "vl_error.h"
#include "vl_alloc.h"
#include "raycast.h"
#include "cpu.h"
#include "vl_limits.h"

#define VL_VOLUME_MAX_DIM VL_MAX_DIM
#define VL_VOLUME_MAX_PADDED VL_MAX_PADDED_VOXELS
/* Bytes past an 8-bit volume's last voxel: a sampler's 32-bit read at the last byte. */
#define VL_VOXEL_SLACK 8

struct vl_volume {
    uint32_t dims[3];
    double spacing[3];
    vl_value_map map;
    uint16_t *q16;   /* padded: (dims[0]+2) x (dims[1]+2) x (dims[2]+2); NULL for 8-bit */
    uint8_t *u8;     /* the same for 8-bit values (q16 = byte << 8), else NULL */
    uint16_t *zpair; /* NULL, or the z-pairs of 8-bit values (see vl_voxels) */
    size_t stride_y, stride_z;
    size_t padded;              /* voxels in the padded array */
    uint64_t *slice_generation; /* dims[2] */
    uint16_t *brick_min, *brick_max;
    uint32_t bricks[3];
    int have_seq;
    uint64_t last_seq;
    vl_volume_counters counters;
};

static int is_integer_type(vl_sample_type t)
{
    return t == VL_U8 || t == VL_S8 || t == VL_U16 || t == VL_S16 || t == VL_U32 || t == VL_S32;
}

vl_value_map vl_value_map_for_range(vl_sample_type type, double lo, double hi)
{
    vl_value_map m;
    if (!(hi >= lo)) {
        lo = 0;
        hi = 1;
    }
    if (is_integer_type(type) && hi - lo <= 65535.0) {
        /* exact: q = (v - lo) << shift, the largest shift that keeps the range in 16 bits */
        int shift = 0;
        while (shift < 15 && (hi - lo) * (double)(2u << shift) <= 65535.0)
            shift++;
        m.offset = lo;
        m.shift = shift;
        m.scale = 1.0 / (double)(1u << shift);
        return m;
    }
    m.offset = lo;
    m.scale = hi > lo ? (hi - lo) / 65535.0 : 1.0;
    m.shift = -1;
    return m;
}

vl_value_map vl_value_map_for_type(vl_sample_type type)
{
    switch (type) {
    case VL_U8:
        return vl_value_map_for_range(type, 0, 255);
    case VL_S8:
        return vl_value_map_for_range(type, -128, 127);
    case VL_U16:
        return vl_value_map_for_range(type, 0, 65535);
    case VL_S16:
        return vl_value_map_for_range(type, -32768, 32767);
    case VL_U32:
        return vl_value_map_for_range(type, 0, 4294967295.0);
    case VL_S32:
        return vl_value_map_for_range(type, -2147483648.0, 2147483647.0);
    default:
        return vl_value_map_for_range(type, 0, 1);
    }
}

/*
 * The distance between slice planes, in voxels: at least a plane, and for planes larger
 * than 4 KiB an odd number of 64-byte lines past a multiple of 4 KiB (25 of 64), so
 * that a ray crossing plane after plane reads cache lines spread over all sets of a
 * 4 KiB-way cache rather than two (258^2 voxels of 2 bytes are 32.5 x 4 KiB): measured
 * 5-7 % faster on 256^3 volumes.
 */
static uint64_t plane_stride(uint64_t voxels)
{
    if (voxels < 2048)
        return voxels;
    return voxels + (800 + 2048 - voxels % 2048) % 2048;
}

int vl_volume_create(vl_volume **out, const uint32_t dims[3], const double spacing[3],
                     vl_value_map map)
{
    for (int i = 0; i < 3; i++)
        if (dims[i] == 0 || dims[i] > VL_VOLUME_MAX_DIM || !(spacing[i] > 0) ||
            !isfinite(spacing[i]))
            return VL_ERR_RANGE;
    uint64_t plane = plane_stride(((uint64_t)dims[0] + 2) * ((uint64_t)dims[1] + 2));
    uint64_t padded = plane * ((uint64_t)dims[2] + 2);
    if (padded > VL_VOLUME_MAX_PADDED || !(map.scale > 0))
        return VL_ERR_RANGE;

    vl_volume *v = vl_calloc(1, sizeof *v);
    if (!v)
        goto fail;
    v->padded = (size_t)padded;
    v->stride_y = (size_t)dims[0] + 2;
    v->stride_z = (size_t)plane;
    memcpy(v->dims, dims, sizeof v->dims);
    /* 8-bit values (every q16 a multiple of 256) one byte a voxel; the samplers read 32
     * bits at a voxel's byte, so a few bytes of slack past the last */
    if (map.shift >= 8)
        v->u8 = vl_calloc((size_t)padded + VL_VOXEL_SLACK, 1);
    else
        v->q16 = vl_calloc((size_t)padded, sizeof *v->q16);
    if (!v->u8 && !v->q16)
        goto fail_volume;
    /* the z-pairs where the CPU's sampler gathers them; without the memory for them the
     * sampler reads the bytes instead (the same bits) */
    if (v->u8 && vl_cpu_gathers())
        v->zpair = vl_calloc((size_t)padded, sizeof *v->zpair);
    v->slice_generation = vl_calloc(dims[2], sizeof *v->slice_generation);
    if (!v->slice_generation)
        goto fail_voxels;
    size_t n_bricks = 1;
    for (int i = 0; i < 3; i++) {
        /* padded indices 0 .. dims + 1, bricks start every 1 << VL_BRICK_SHIFT */
        v->bricks[i] = ((dims[i] + 1) >> VL_BRICK_SHIFT) + 1;
        n_bricks *= v->bricks[i];
    }
    v->brick_min = vl_calloc(n_bricks, sizeof *v->brick_min);
    v->brick_max = vl_calloc(n_bricks, sizeof *v->brick_max);
    if (!v->brick_min || !v->brick_max)
        goto fail_bricks;
    memcpy(v->spacing, spacing, sizeof v->spacing);
    v->map = map;
    *out = v;
    return VL_OK;

fail_bricks:
    vl_free(v->brick_min);
    vl_free(v->brick_max);
    vl_free(v->slice_generation);
fail_voxels:
    vl_free(v->zpair);
    vl_free(v->u8);
    vl_free(v->q16);
fail_volume:
    vl_free(v);
fail:
    return VL_ERR_NOMEM;
}

void vl_volume_destroy(vl_volume *v)
{
    if (!v)
        return;
    vl_free(v->brick_min);
    vl_free(v->brick_max);
    vl_free(v->slice_generation);
    vl_free(v->zpair);
    vl_free(v->u8);
    vl_free(v->q16);
    vl_free(v);
}

/* Minimum and maximum over brick (bx, by, bz)'s padded voxels. */
static void update_brick(vl_volume *v, uint32_t bx, uint32_t by, uint32_t bz)
{
    uint32_t lo[3] = {bx << VL_BRICK_SHIFT, by << VL_BRICK_SHIFT, bz << VL_BRICK_SHIFT}, hi[3];
    for (int a = 0; a < 3; a++) {
        hi[a] = lo[a] + (1u << VL_BRICK_SHIFT);
        if (hi[a] > v->dims[a] + 1)
            hi[a] = v->dims[a] + 1;
    }
    vl_voxels vox = vl_volume_voxels(v);
    uint32_t mn = 65535, mx = 0;
    for (uint32_t z = lo[2]; z <= hi[2]; z++)
        for (uint32_t y = lo[1]; y <= hi[1]; y++) {
            size_t row = z * v->stride_z + y * v->stride_y;
            for (uint32_t x = lo[0]; x <= hi[0]; x++) {
                uint32_t q = vl_voxels_q16(&vox, row + x);
                mn = q < mn ? q : mn;
                mx = q > mx ? q : mx;
            }
        }
    size_t i = bx + (size_t)v->bricks[0] * (by + (size_t)v->bricks[1] * bz);
    v->brick_min[i] = (uint16_t)mn;
    v->brick_max[i] = (uint16_t)mx;
}

/* Recomputes the bricks that contain padded slice plane zp. */
static void update_bricks_of_plane(vl_volume *v, uint32_t zp)
{
    for (uint32_t bz = 0; bz < v->bricks[2]; bz++) {
        uint32_t z0 = bz << VL_BRICK_SHIFT;
        if (zp < z0 || zp > z0 + (1u << VL_BRICK_SHIFT))
            continue;
        for (uint32_t by = 0; by < v->bricks[1]; by++)
            for (uint32_t bx = 0; bx < v->bricks[0]; bx++)
                update_brick(v, bx, by, bz);
    }
}

static void update_all_bricks(vl_volume *v)
{
    for (uint32_t bz = 0; bz < v->bricks[2]; bz++)
        for (uint32_t by = 0; by < v->bricks[1]; by++)
            for (uint32_t bx = 0; bx < v->bricks[0]; bx++)
                update_brick(v, bx, by, bz);
}

/* The z-pairs of padded planes z0 .. z1 (each reads its plane and the next; the last
 * plane has none and repeats itself). */
static void update_zpairs(vl_volume *v, uint32_t z0, uint32_t z1)
{
    size_t plane = v->stride_z;
    for (uint32_t z = z0; z <= z1; z++) {
        const uint8_t *q = v->u8 + z * plane, *next = z <= v->dims[2] ? q + plane : q;
        uint16_t *w = v->zpair + z * plane;
        for (size_t i = 0; i < plane; i++)
            w[i] = (uint16_t)(q[i] | next[i] << 8);
    }
}

static double sample_value(const void *px, vl_sample_type type, size_t i)
{
    switch (type) {
    case VL_U8:
        return ((const uint8_t *)px)[i];
    case VL_S8:
        return ((const int8_t *)px)[i];
    case VL_U16:
        return ((const uint16_t *)px)[i];
    case VL_S16:
        return ((const int16_t *)px)[i];
    case VL_U32:
        return ((const uint32_t *)px)[i];
    case VL_S32:
        return ((const int32_t *)px)[i];
    case VL_F32:
        return ((const float *)px)[i];
    case VL_F64:
        return ((const double *)px)[i];
    default:
        return 0;
    }
}

/* One sample through the value map, clamped (and counted) outside it. */
static uint16_t quantise(const vl_value_map *m, double v, uint64_t *clamped)
{
    double q;
    if (m->shift >= 0)
        q = (v - m->offset) * (double)(1u << m->shift); /* exact for integer data */
    else
        q = floor((v - m->offset) / m->scale + 0.5);
    if (q >= 0 && q <= 65535)
        return (uint16_t)q;
    (*clamped)++;
    return q > 0 ? 65535 : 0; /* NaN clamps to 0 */
}

/* Padded voxel i set to q16 value q (a multiple of 256 in an 8-bit volume). */
static void put_voxel(vl_volume *v, size_t i, uint32_t q)
{
    if (v->u8)
        v->u8[i] = (uint8_t)(q >> 8);
    else
        v->q16[i] = (uint16_t)q;
}

/* Copies n voxels from padded index from to padded index to. */
static void copy_voxels(vl_volume *v, size_t to, size_t from, size_t n)
{
    if (v->u8)
        memcpy(v->u8 + to, v->u8 + from, n);
    else
        memcpy(v->q16 + to, v->q16 + from, n * sizeof *v->q16);
}

/* Copies the edge voxels of row/slice z into the padding around it. */
static void pad_slice(vl_volume *v, uint32_t zp)
{
    vl_voxels vox = vl_volume_voxels(v);
    size_t s = zp * v->stride_z;
    uint32_t nx = v->dims[0], ny = v->dims[1];
    for (uint32_t y = 1; y <= ny; y++) {
        size_t row = s + y * v->stride_y;
        put_voxel(v, row, vl_voxels_q16(&vox, row + 1));
        put_voxel(v, row + nx + 1, vl_voxels_q16(&vox, row + nx));
    }
    copy_voxels(v, s, s + v->stride_y, v->stride_y);
    copy_voxels(v, s + (ny + 1) * v->stride_y, s + ny * v->stride_y, v->stride_y);
}

static void store_slice(vl_volume *v, uint32_t z, const void *pixels, vl_sample_type type)
{
    uint32_t nx = v->dims[0], ny = v->dims[1];
    uint32_t zp = z + 1;
    size_t s = zp * v->stride_z;
    for (uint32_t y = 0; y < ny; y++) {
        size_t row = s + (y + 1) * v->stride_y + 1, base = (size_t)y * nx;
        for (uint32_t x = 0; x < nx; x++)
            put_voxel(v, row + x,
                      quantise(&v->map, sample_value(pixels, type, base + x),
                               &v->counters.samples_clamped));
    }
    pad_slice(v, zp);
    if (z == 0)
        copy_voxels(v, 0, s, v->stride_z);
    if (z == v->dims[2] - 1)
        copy_voxels(v, s + v->stride_z, s, v->stride_z);
    v->slice_generation[z]++;
}

int vl_volume_put_slice(vl_volume *v, uint32_t z, const void *pixels, vl_sample_type type,
                        uint64_t seq)
{
    if (v->have_seq && seq > v->last_seq + 1)
        v->counters.slices_dropped += seq - v->last_seq - 1;
    if (!v->have_seq || seq > v->last_seq)
        v->last_seq = seq;
    v->have_seq = 1;
    if (z >= v->dims[2] || !pixels || vl_type_size(type) == 0) {
        v->counters.slices_dropped++;
        return VL_ERR_ARG;
    }
    v->counters.slices_received++;
    store_slice(v, z, pixels, type);
    /* the slice and, at the ends, the padding planes that copy it */
    update_bricks_of_plane(v, z + 1);
    if (z == 0)
        update_bricks_of_plane(v, 0);
    if (z == v->dims[2] - 1)
        update_bricks_of_plane(v, z + 2);
    if (v->zpair) /* the planes that read the slice's: its own and the one before */
        update_zpairs(v, z, z == v->dims[2] - 1 ? z + 2 : z + 1);
    return VL_OK;
}

int vl_volume_put_all(vl_volume *v, const void *samples, vl_sample_type type)
{
    size_t slice_bytes = (size_t)v->dims[0] * v->dims[1] * vl_type_size(type);
    if (!samples || !slice_bytes)
        return VL_ERR_ARG;
    for (uint32_t z = 0; z < v->dims[2]; z++) {
        store_slice(v, z, (const char *)samples + z * slice_bytes, type);
        v->counters.slices_received++;
    }
    update_all_bricks(v);
    if (v->zpair)
        update_zpairs(v, 0, v->dims[2] + 1);
    return VL_OK;
}

const uint32_t *vl_volume_dims(const vl_volume *v)
{
    return v->dims;
}
const double *vl_volume_spacing(const vl_volume *v)
{
    return v->spacing;
}
vl_value_map vl_volume_map(const vl_volume *v)
{
    return v->map;
}
vl_volume_counters vl_volume_get_counters(const vl_volume *v)
{
    return v->counters;
}

uint64_t vl_volume_slice_generation(const vl_volume *v, uint32_t z)
{
    return z < v->dims[2] ? v->slice_generation[z] : 0;
}

vl_voxels vl_volume_voxels(const vl_volume *v)
{
    vl_voxels x;
    x.q16 = v->q16;
    x.u8 = v->u8;
    x.zpair = v->zpair;
    x.stride_y = v->stride_y;
    x.stride_z = v->stride_z;
    x.last_corner = (uint32_t)(v->stride_z * (v->dims[2] + 1) - v->stride_y - 2);
    memcpy(x.dims, v->dims, sizeof x.dims);
    return x;
}

vl_bricks vl_volume_bricks(const vl_volume *v)
{
    vl_bricks b;
    b.min_q16 = v->brick_min;
    b.max_q16 = v->brick_max;
    memcpy(b.n, v->bricks, sizeof b.n);
    return b;
}

double vl_volume_bytes_per_voxel(const vl_volume *v)
{
    return (double)vl_volume_resident_bytes(v) /
           ((double)v->dims[0] * (double)v->dims[1] * (double)v->dims[2]);
}

size_t vl_volume_resident_bytes(const vl_volume *v)
{
    size_t bricks = (size_t)v->bricks[0] * v->bricks[1] * v->bricks[2];
    size_t bytes = v->u8 ? v->padded + VL_VOXEL_SLACK : v->padded * sizeof *v->q16;
    return bytes + (v->zpair ? v->padded * sizeof *v->zpair : 0) +
           2 * bricks * sizeof *v->brick_min + v->dims[2] * sizeof *v->slice_generation;
}

int vl_volume_set_zpairs(vl_volume *v, int on)
{
    if (!on || !v->u8 || !vl_cpu_gathers()) {
        vl_free(v->zpair);
        v->zpair = NULL;
        return VL_OK;
    }
    if (v->zpair)
        return VL_OK;
    v->zpair = vl_calloc(v->padded, sizeof *v->zpair);
    if (!v->zpair)
        return VL_ERR_NOMEM;
    update_zpairs(v, 0, v->dims[2] + 1);
    return VL_OK;
}
