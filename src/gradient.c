/* The normal field of gradient shading: central differences per voxel, quantised, kept
 * up to date slab by slab as slices are written. IEEE double arithmetic without library
 * calls beyond sqrt (correctly rounded everywhere) and no contraction (-ffp-contract=off),
 * so every architecture builds the same bits. */
#include <math.h>
#include <string.h>
#include "effects.h"
#include "vl_alloc.h"
#include "vl_error.h"

int vl_gradient_init(vl_gradient *g, const vl_volume *vol)
{
    memset(g, 0, sizeof *g);
    vl_voxels v = vl_volume_voxels(vol);
    const double *sp = vl_volume_spacing(vol);
    double smallest = sp[0] < sp[1] ? sp[0] : sp[1];
    smallest = smallest < sp[2] ? smallest : sp[2];
    memcpy(g->dims, v.dims, sizeof g->dims);
    for (int a = 0; a < 3; a++)
        g->inv_spacing[a] = smallest / sp[a];
    g->words = v.stride_z * ((size_t)v.dims[2] + 2);
    g->normal = vl_calloc(g->words, sizeof *g->normal);
    g->generation = vl_calloc(v.dims[2], sizeof *g->generation);
    if (!g->normal || !g->generation) {
        vl_gradient_free(g);
        return VL_ERR_NOMEM;
    }
    return VL_OK;
}

void vl_gradient_free(vl_gradient *g)
{
    vl_free(g->normal);
    vl_free(g->generation);
    memset(g, 0, sizeof *g);
}

static int32_t round_half_up(double x)
{
    return (int32_t)floor(x + 0.5);
}

/* One component: the unit normal's n in Q7, quantised to `levels` steps per unit. */
static uint32_t component_q7(double n, int32_t levels)
{
    int32_t q = round_half_up(n * levels);
    int32_t q7 = levels == 127 ? q : round_half_up((double)q * 127 / levels);
    return (uint32_t)(uint8_t)(int8_t)q7;
}

/* The difference of the voxels d either side of padded voxel i. */
static double central_difference(const vl_voxels *v, size_t i, size_t d)
{
    return (double)vl_voxels_q16(v, i + d) - (double)vl_voxels_q16(v, i - d);
}

/* The word of padded voxel i (see effects.h). */
static uint32_t normal_word(const vl_gradient *g, const vl_voxels *v, size_t i)
{
    double d[3] = {central_difference(v, i, 1) * g->inv_spacing[0],
                   central_difference(v, i, v->stride_y) * g->inv_spacing[1],
                   central_difference(v, i, v->stride_z) * g->inv_spacing[2]};
    double len2 = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]); /* twice |grad v| */
    double m = len2 * 0.5 * 255 / VL_GRADIENT_FULL_Q16;
    uint32_t mag = m >= 255 ? 255u : (uint32_t)round_half_up(m);
    if (len2 * 0.5 < VL_GRADIENT_MIN_Q16)
        return mag << 24;
    int32_t levels = (1 << (g->bits - 1)) - 1;
    uint32_t w = mag << 24;
    for (int c = 0; c < 3; c++)
        w |= component_q7(-d[c] / len2, levels) << (8 * c);
    return w;
}

void vl_gradient_update_slab(vl_gradient *g, const vl_voxels *v, uint32_t z0, uint32_t z1)
{
    if (z1 >= g->dims[2])
        z1 = g->dims[2] - 1;
    for (uint32_t z = z0; z <= z1; z++)
        for (uint32_t y = 0; y < g->dims[1]; y++) {
            size_t at = 1 + (y + 1) * v->stride_y + (z + 1) * v->stride_z;
            for (uint32_t x = 0; x < g->dims[0]; x++)
                g->normal[at + x] = normal_word(g, v, at + x);
        }
}

uint32_t vl_gradient_sync(vl_gradient *g, const vl_volume *vol, uint32_t bits)
{
    vl_voxels v = vl_volume_voxels(vol);
    uint32_t done = 0, nz = g->dims[2];
    if (bits != g->bits) {
        g->bits = bits;
        memset(g->generation, 0xff, nz * sizeof *g->generation); /* never a generation */
    }
    /* slices whose neighbours changed: a run from lo to hi is recomputed at once */
    for (uint32_t z = 0; z < nz;) {
        if (vl_volume_slice_generation(vol, z) == g->generation[z]) {
            z++;
            continue;
        }
        uint32_t lo = z, hi = z;
        while (hi + 1 < nz && vl_volume_slice_generation(vol, hi + 1) != g->generation[hi + 1])
            hi++;
        for (uint32_t k = lo; k <= hi; k++)
            g->generation[k] = vl_volume_slice_generation(vol, k);
        uint32_t from = lo ? lo - 1 : 0, to = hi + 1 < nz ? hi + 1 : hi;
        vl_gradient_update_slab(g, &v, from, to);
        done += to - from + 1;
        z = hi + 1;
    }
    return done;
}
