/* The light volume of single scattering: the transmittance from a directional light to
 * each cell's centre, swept plane by plane along the light's main axis in fixed point
 * (each cell: the previous plane's transmittance interpolated where the light comes from,
 * times one segment's transmittance through the cell's own extinction). */
#include <math.h>
#include <string.h>
#include "effects.h"
#include "sample.h"
#include "vl_alloc.h"
#include "vl_error.h"
#include "vl_fixed.h"

#define ONE_T VL_ONE_Q15 /* transmittance 1 in the cells' Q15 */

int vl_light_init(vl_light *l, const vl_volume *vol)
{
    memset(l, 0, sizeof *l);
    l->generation = vl_calloc(vl_volume_dims(vol)[2], sizeof *l->generation);
    return l->generation ? VL_OK : VL_ERR_NOMEM;
}

void vl_light_free(vl_light *l)
{
    vl_free(l->t_q15);
    vl_free(l->generation);
    memset(l, 0, sizeof *l);
}

int vl_light_reserve(vl_light *l, const vl_volume *vol, uint32_t grid)
{
    uint32_t shift = grid == 1 ? 0 : grid == 2 ? 1 : grid == 4 ? 2 : 3;
    if (shift == 3)
        return VL_ERR_ARG;
    const uint32_t *dims = vl_volume_dims(vol);
    size_t cells = 1;
    uint32_t n[3];
    for (int a = 0; a < 3; a++) {
        n[a] = (dims[a] + grid - 1) >> shift;
        cells *= n[a];
    }
    if (cells > l->capacity) {
        uint16_t *t = vl_calloc(cells, sizeof *t);
        if (!t)
            return VL_ERR_NOMEM;
        vl_free(l->t_q15);
        l->t_q15 = t;
        l->capacity = cells;
    }
    if (shift != l->shift || !l->cells)
        l->valid = 0;
    l->shift = shift;
    l->cells = cells;
    memcpy(l->n, n, sizeof l->n);
    return VL_OK;
}

/* How the sweep goes: planes along axis d (sign s), the light's offset per plane on the
 * other two axes a, b as a floor and a Q15 weight of where it comes from. */
typedef struct {
    int d, a, b, s;
    int32_t off[2], w_q15[2];
    size_t stride[3];
} sweep;

static sweep sweep_for(const vl_light *l, const double spacing[3], const double dir[3])
{
    sweep w;
    double di[3];
    for (int k = 0; k < 3; k++)
        di[k] = dir[k] / spacing[k];
    w.d = fabs(di[0]) >= fabs(di[1]) && fabs(di[0]) >= fabs(di[2]) ? 0
          : fabs(di[1]) >= fabs(di[2])                             ? 1
                                                                   : 2;
    w.a = w.d == 0 ? 1 : 0;
    w.b = w.d == 2 ? 1 : 2;
    w.s = di[w.d] >= 0 ? 1 : -1;
    const int other[2] = {w.a, w.b};
    for (int k = 0; k < 2; k++) {
        double u = -di[other[k]] / fabs(di[w.d]); /* where the light was one plane before */
        double f = floor(u);
        int32_t q = (int32_t)floor((u - f) * ONE_T + 0.5);
        w.off[k] = (int32_t)f + (q == ONE_T);
        w.w_q15[k] = q == ONE_T ? 0 : q;
    }
    w.stride[0] = 1;
    w.stride[1] = l->n[0];
    w.stride[2] = (size_t)l->n[0] * l->n[1];
    return w;
}

/* The previous plane's transmittance at cell (i, j) of it, 1 outside the volume. */
static int32_t prev_t(const vl_light *l, const sweep *w, size_t plane, int64_t i, int64_t j)
{
    if (i < 0 || j < 0 || i >= l->n[w->a] || j >= l->n[w->b])
        return ONE_T;
    return l->t_q15[plane + (size_t)i * w->stride[w->a] + (size_t)j * w->stride[w->b]];
}

/* The light arriving at cell (i, j) of plane k from plane k - s. */
static int32_t upstream(const vl_light *l, const sweep *w, size_t prev, uint32_t i, uint32_t j)
{
    int64_t i0 = (int64_t)i + w->off[0], j0 = (int64_t)j + w->off[1];
    int32_t t00 = prev_t(l, w, prev, i0, j0), t10 = prev_t(l, w, prev, i0 + 1, j0);
    int32_t t01 = prev_t(l, w, prev, i0, j0 + 1), t11 = prev_t(l, w, prev, i0 + 1, j0 + 1);
    return vl_lerp_q15(vl_lerp_q15(t00, t10, w->w_q15[0]), vl_lerp_q15(t01, t11, w->w_q15[0]),
                       w->w_q15[1]);
}

/* The value at cell c's centre (trilinear; inside the volume). */
static uint32_t cell_value(const vl_light *l, const vl_voxels *v, const uint32_t c[3])
{
    int64_t p[3];
    for (int a = 0; a < 3; a++) {
        /* centre c g + (g - 1) / 2 of the unpadded voxels, then the padding's 1 */
        int64_t twice = ((int64_t)c[a] << (l->shift + 1)) + ((1 << l->shift) - 1);
        int64_t cap = 2 * ((int64_t)v->dims[a] - 1);
        p[a] = ((twice < cap ? twice : cap) << 31) + ((int64_t)1 << 32);
    }
    return sample(v, p, VL_SAMPLE_TRILINEAR);
}

/* The cells of plane k (along w->d) whose z lies in [zlo, zhi]. */
static void sweep_plane(vl_light *l, const sweep *w, const vl_voxels *v, uint32_t k, int first,
                        uint32_t zlo, uint32_t zhi)
{
    size_t plane = (size_t)k * w->stride[w->d], prev = plane - (ptrdiff_t)w->s * w->stride[w->d];
    uint32_t c[3];
    c[w->d] = k;
    for (uint32_t j = 0; j < l->n[w->b]; j++)
        for (uint32_t i = 0; i < l->n[w->a]; i++) {
            c[w->a] = i;
            c[w->b] = j;
            if (c[2] < zlo || c[2] > zhi)
                continue;
            uint32_t e = (cell_value(l, v, c) + VL_TF_ROUND) >> VL_TF_SHIFT;
            int32_t t = first ? ONE_T : upstream(l, w, prev, i, j);
            uint32_t keep = VL_ONE_Q30 - (first ? l->alpha_half_q30[e] : l->alpha_full_q30[e]);
            l->t_q15[plane + (size_t)i * w->stride[w->a] + (size_t)j * w->stride[w->b]] =
                (uint16_t)(((uint64_t)t * keep + VL_ROUND_NEAREST_Q30) >> 30);
        }
}

/* The segment opacities of one plane step (and of the half step into the first plane). */
static void light_alphas(vl_light *l, const vl_tf_table *tf, double len_vox)
{
    uint32_t full = (uint32_t)(len_vox * VL_ONE_Q16 + 0.5), half = (full + 1) / 2;
    for (uint32_t i = 0; i < VL_TF_ENTRIES; i++) {
        l->alpha_full_q30[i] = vl_segment_alpha_q30(tf->rho[i].rho_q40, full);
        l->alpha_half_q30[i] = vl_segment_alpha_q30(tf->rho[i].rho_q40, half);
    }
}

void vl_light_update(vl_light *l, const vl_voxels *v, const double spacing[3], double vox_len,
                     const vl_tf_table *tf, const double dir[3], uint32_t z0, uint32_t z1)
{
    sweep w = sweep_for(l, spacing, dir);
    /* a plane step is one cell along d: g spacing[d] / |dir[d]| long */
    light_alphas(l, tf, ((double)(1u << l->shift) * spacing[w.d] / fabs(dir[w.d])) / vox_len);
    /* cells whose centre samples read slices z0 .. z1, and those their light reaches */
    uint32_t lo = (z0 ? z0 - 1 : 0) >> l->shift, hi = (z1 + 1) >> l->shift;
    double dz = dir[2] / spacing[2];
    uint32_t zlo = dz < 0 ? 0 : lo, zhi = dz > 0 ? l->n[2] - 1 : hi;
    for (uint32_t kk = 0; kk < l->n[w.d]; kk++) {
        uint32_t k = w.s > 0 ? kk : l->n[w.d] - 1 - kk;
        sweep_plane(l, &w, v, k, kk == 0, zlo, zhi);
    }
}

uint32_t vl_light_sync(vl_light *l, const vl_volume *vol, double vox_len, const vl_tf_table *tf,
                       const double dir[3], int rebuild)
{
    vl_voxels v = vl_volume_voxels(vol);
    const double *sp = vl_volume_spacing(vol);
    uint32_t nz = v.dims[2], done = 0;
    if (rebuild || !l->valid || memcmp(l->light, dir, sizeof l->light)) {
        vl_light_update(l, &v, sp, vox_len, tf, dir, 0, nz - 1);
        for (uint32_t z = 0; z < nz; z++)
            l->generation[z] = vl_volume_slice_generation(vol, z);
        memcpy(l->light, dir, sizeof l->light);
        l->valid = 1;
        return nz;
    }
    for (uint32_t z = 0; z < nz;) {
        if (vl_volume_slice_generation(vol, z) == l->generation[z]) {
            z++;
            continue;
        }
        uint32_t hi = z;
        while (hi + 1 < nz && vl_volume_slice_generation(vol, hi + 1) != l->generation[hi + 1])
            hi++;
        for (uint32_t k = z; k <= hi; k++)
            l->generation[k] = vl_volume_slice_generation(vol, k);
        vl_light_update(l, &v, sp, vox_len, tf, dir, z, hi);
        done += hi - z + 1;
        z = hi + 1;
    }
    return done;
}
