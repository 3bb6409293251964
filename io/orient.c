/* One orientation convention for every format: the file's patient frame to the volume's axes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "vl_error.h"
#include "vl_volume.h"

/* The renderer's front view (eye on +z, +x to the right, +y up) shows the patient from
 * the front, head up: volume +x is the patient's left, +y superior, +z anterior. In LPS
 * components that is x = +L (component 0), y = +S (component 2), z = -P (component 1). */
static const int vl_target_of_component[3] = {0, 2, 1};
static const int vl_target_sign[3] = {+1, -1, +1}; /* by LPS component: L, P, S */

static char vl_orient_letter(int component, int sign)
{
    static const char pos[3] = {'L', 'P', 'S'}, neg[3] = {'R', 'A', 'I'};
    return sign > 0 ? pos[component] : neg[component];
}

/* Which patient axis the step vector runs along, its sign and length; VL_ERR_UNSUPPORTED
 * when it is tilted by more than VL_ORIENT_TILT_MAX (sine of the angle). */
static int vl_orient_axis(const char *name, int a, const double v[3], int *component, int *sign,
                          double *len, vl_err *err)
{
    double len2 = 0;
    int c = 0;
    for (int i = 0; i < 3; i++) {
        if (!isfinite(v[i]))
            return vl_fail(err, VL_ERR_FORMAT, "%s: axis %d's direction is not finite", name, a);
        len2 += v[i] * v[i];
        if (fabs(v[i]) > fabs(v[c]))
            c = i;
    }
    *len = sqrt(len2);
    if (!(*len > 0) || *len > 1e300)
        return vl_fail(err, VL_ERR_FORMAT, "%s: axis %d has voxel size %g; it must be positive",
                       name, a, *len);
    for (int i = 0; i < 3; i++)
        if (i != c && fabs(v[i]) > VL_ORIENT_TILT_MAX * *len)
            return vl_fail(err, VL_ERR_UNSUPPORTED,
                           "%s: oblique volume: axis %d (%g, %g, %g in LPS) is tilted %.3g "
                           "degrees from the patient axes; voxlum refuses oblique volumes "
                           "(resample to an axis-aligned grid first)",
                           name, a, v[0], v[1], v[2],
                           asin(sqrt(1 - v[c] * v[c] / len2)) * 57.29577951308232);
    *component = c;
    *sign = v[c] > 0 ? 1 : -1;
    return VL_OK;
}

/* Moves every sample to its place in the reordered grid: output axis to[a] takes input
 * axis a, reversed where flip[a]. */
static int vl_orient_permute(const char *name, vl_raw_volume *v, const int to[3], const int flip[3],
                             const uint32_t out_dims[3], vl_err *err)
{
    size_t tsize = vl_type_size(v->type);
    size_t out_stride[3] = {1, out_dims[0], (size_t)out_dims[0] * out_dims[1]};
    size_t n = (size_t)v->dims[0] * v->dims[1] * v->dims[2];
    uint8_t *dst = malloc(n * tsize);
    if (!dst)
        return vl_fail(err, VL_ERR_NOMEM, "%s: out of memory reordering %zu voxels", name, n);
    ptrdiff_t step[3], base = 0;
    for (int a = 0; a < 3; a++) {
        step[a] = flip[a] ? -(ptrdiff_t)out_stride[to[a]] : (ptrdiff_t)out_stride[to[a]];
        if (flip[a])
            base += (ptrdiff_t)(v->dims[a] - 1) * (ptrdiff_t)out_stride[to[a]];
    }
    const uint8_t *src = v->data;
    for (uint32_t k = 0; k < v->dims[2]; k++)
        for (uint32_t j = 0; j < v->dims[1]; j++) {
            ptrdiff_t o = base + (ptrdiff_t)k * step[2] + (ptrdiff_t)j * step[1];
            for (uint32_t i = 0; i < v->dims[0]; i++, o += step[0], src += tsize)
                memcpy(dst + (size_t)o * tsize, src, tsize);
        }
    free(v->data);
    v->data = dst;
    memcpy(v->dims, out_dims, sizeof v->dims);
    return VL_OK;
}

int vl_volume_orient(const char *name, vl_raw_volume *v, const double axis[3][3],
                     const double *origin, const char *source, vl_err *err)
{
    int to[3], flip[3], taken[3] = {0, 0, 0};
    double len[3];
    vl_orientation o;
    memset(&o, 0, sizeof o);
    for (int a = 0; a < 3; a++) {
        int c = 0, sign = 1;
        int rc = vl_orient_axis(name, a, axis[a], &c, &sign, &len[a], err);
        if (rc < 0)
            return rc;
        if (taken[c]++)
            return vl_fail(err, VL_ERR_FORMAT,
                           "%s: two axes run along the same patient axis "
                           "(%c); the orientation is degenerate",
                           name, vl_orient_letter(c, 1));
        to[a] = vl_target_of_component[c];
        flip[a] = sign != vl_target_sign[c];
        o.stored[a] = vl_orient_letter(c, sign);
    }
    if (origin) {
        /* The new voxel (0,0,0) is the old one at the far end of every flipped axis. */
        for (int i = 0; i < 3; i++) {
            o.origin_lps_mm[i] = origin[i];
            for (int a = 0; a < 3; a++)
                if (flip[a])
                    o.origin_lps_mm[i] += (double)(v->dims[a] - 1) * axis[a][i];
            if (!isfinite(o.origin_lps_mm[i]))
                return vl_fail(err, VL_ERR_FORMAT, "%s: the origin is not finite", name);
        }
        o.has_origin = 1;
    }
    uint32_t out_dims[3];
    double out_spacing[3];
    for (int a = 0; a < 3; a++) {
        out_dims[to[a]] = v->dims[a];
        out_spacing[to[a]] = len[a];
    }
    int identity = to[0] == 0 && to[1] == 1 && to[2] == 2 && !flip[0] && !flip[1] && !flip[2];
    if (!identity) {
        int rc = vl_orient_permute(name, v, to, flip, out_dims, err);
        if (rc < 0)
            return rc;
    }
    memcpy(v->spacing, out_spacing, sizeof v->spacing);
    o.known = 1;
    o.source = source;
    v->orient = o;
    return VL_OK;
}
