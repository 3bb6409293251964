/* A file's rescale (data units = slope * stored + intercept) applied once, on loading. */
#include <math.h>
#include <stdlib.h>
#include "vl_error.h"
#include "vl_volume.h"

static int vl_is_integer(double x)
{
    return isfinite(x) && x == floor(x) && fabs(x) < 2147483648.0;
}

static int vl_type_is_integer(vl_sample_type t)
{
    return t != VL_F32 && t != VL_F64;
}

/* The narrowest type holding every value of [lo, hi] exactly (integers), else a float. */
static vl_sample_type vl_rescale_type(vl_sample_type src, double lo, double hi, int exact)
{
    static const struct {
        vl_sample_type t;
        double lo, hi;
    } ints[] = {{VL_U8, 0, 255},           {VL_S8, -128, 127},
                {VL_U16, 0, 65535},        {VL_S16, -32768, 32767},
                {VL_U32, 0, 4294967295.0}, {VL_S32, -2147483648.0, 2147483647.0}};
    if (exact)
        for (size_t i = 0; i < sizeof ints / sizeof ints[0]; i++)
            if (lo >= ints[i].lo && hi <= ints[i].hi)
                return ints[i].t;
    /* float32 carries 24 bits: every 8- and 16-bit stored value stays distinct. */
    return src == VL_U8 || src == VL_S8 || src == VL_U16 || src == VL_S16 || src == VL_F32 ? VL_F32
                                                                                           : VL_F64;
}

static void vl_store(void *data, vl_sample_type t, size_t i, double x)
{
    switch (t) {
    case VL_U8:
        ((uint8_t *)data)[i] = (uint8_t)x;
        break;
    case VL_S8:
        ((int8_t *)data)[i] = (int8_t)x;
        break;
    case VL_U16:
        ((uint16_t *)data)[i] = (uint16_t)x;
        break;
    case VL_S16:
        ((int16_t *)data)[i] = (int16_t)x;
        break;
    case VL_U32:
        ((uint32_t *)data)[i] = (uint32_t)x;
        break;
    case VL_S32:
        ((int32_t *)data)[i] = (int32_t)x;
        break;
    case VL_F32:
        ((float *)data)[i] = (float)x;
        break;
    default:
        ((double *)data)[i] = x;
        break;
    }
}

int vl_volume_rescale(const char *name, vl_raw_volume *v, double slope, double intercept,
                      vl_err *err)
{
    if (!isfinite(slope) || !isfinite(intercept) || slope == 0)
        return vl_fail(err, VL_ERR_FORMAT,
                       "%s: rescale slope %g and intercept %g: the slope "
                       "must be finite and non-zero",
                       name, slope, intercept);
    if (slope == 1 && intercept == 0)
        return VL_OK;
    double a = slope * v->data_min + intercept, b = slope * v->data_max + intercept;
    double lo = a < b ? a : b, hi = a < b ? b : a;
    if (!isfinite(lo) || !isfinite(hi) || fabs(lo) > 3e38 || fabs(hi) > 3e38)
        return vl_fail(err, VL_ERR_RANGE, "%s: rescaled values reach %g..%g, beyond float range",
                       name, lo, hi);
    int exact = vl_type_is_integer(v->type) && vl_is_integer(slope) && vl_is_integer(intercept);
    vl_sample_type t = vl_rescale_type(v->type, lo, hi, exact);
    size_t n = (size_t)v->dims[0] * v->dims[1] * v->dims[2];
    void *out = malloc(n * vl_type_size(t));
    if (!out)
        return vl_fail(err, VL_ERR_NOMEM, "%s: out of memory rescaling %zu voxels", name, n);
    for (size_t i = 0; i < n; i++)
        vl_store(out, t, i, slope * vl_raw_volume_value(v, i) + intercept);
    free(v->data);
    v->data = out;
    v->type = t;
    /* Recomputed from what was stored: float rounding may move the ends slightly. */
    v->data_min = INFINITY;
    v->data_max = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        double x = vl_raw_volume_value(v, i);
        v->data_min = x < v->data_min ? x : v->data_min;
        v->data_max = x > v->data_max ? x : v->data_max;
    }
    return VL_OK;
}
