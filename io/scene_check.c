/* What a scene and its volume must satisfy together before either renderer sees them:
 * the checks that need both, each message naming the key, the limit and what to change. */
#include <math.h>
#include "vl_error.h"
#include "vl_volume.h"

int vl_volume_check_spacing(const char *name, const double spacing[3], vl_err *err)
{
    double lo = HUGE_VAL, hi = 0;
    for (int a = 0; a < 3; a++) {
        if (!(spacing[a] >= VL_SPACING_MIN && spacing[a] <= VL_SPACING_MAX))
            return vl_fail(err, VL_ERR_RANGE,
                           "%s: spacing %g on axis %d is outside %g..%g physical units per "
                           "voxel (give the spacing in other units)",
                           name, spacing[a], a, VL_SPACING_MIN, VL_SPACING_MAX);
        lo = spacing[a] < lo ? spacing[a] : lo;
        hi = spacing[a] > hi ? spacing[a] : hi;
    }
    if (hi > VL_SPACING_RATIO_MAX * lo)
        return vl_fail(err, VL_ERR_RANGE,
                       "%s: spacings %g %g %g differ by more than %g times (a step is a "
                       "fraction of the smallest; resample the volume)",
                       name, spacing[0], spacing[1], spacing[2], VL_SPACING_RATIO_MAX);
    return VL_OK;
}

static int check_data_units(const vl_scene *s, const vl_raw_volume *raw, const char *name,
                            vl_err *err)
{
    double a = s->volume.slope * raw->data_min + s->volume.intercept;
    double b = s->volume.slope * raw->data_max + s->volume.intercept;
    if (!(fabs(a) <= VL_DATA_ABS_MAX && fabs(b) <= VL_DATA_ABS_MAX))
        return vl_fail(err, VL_ERR_RANGE,
                       "%s: [volume] slope %g and intercept %g turn the stored values %g..%g "
                       "into %g..%g data units, outside -%g..%g (lower the slope or intercept)",
                       name, s->volume.slope, s->volume.intercept, raw->data_min,
                       raw->data_max, a, b, VL_DATA_ABS_MAX, VL_DATA_ABS_MAX);
    return VL_OK;
}

static int check_camera(const vl_scene *s, const vl_raw_volume *raw, const char *name,
                        vl_err *err)
{
    const vl_scene_camera *c = &s->camera;
    double diameter2 = 0;
    for (int a = 0; a < 3; a++) {
        double side = raw->dims[a] * raw->spacing[a];
        diameter2 += side * side;
    }
    double diameter = sqrt(diameter2);
    if (c->projection == VL_PERSPECTIVE && !c->distance_fit &&
        c->distance > VL_DISTANCE_MAX_DIAMETERS * diameter)
        return vl_fail(err, VL_ERR_RANGE,
                       "%s: [camera] distance %g is more than %g times the volume's diagonal "
                       "(%g physical units): the volume would be far below a pixel (use 'fit')",
                       name, c->distance, VL_DISTANCE_MAX_DIAMETERS, diameter);
    return VL_OK;
}

static int check_render(const vl_scene *s, const char *name, vl_err *err)
{
    const vl_scene_render *r = &s->render;
    if (r->algorithm == VL_SHELLS && r->order == VL_BACK_TO_FRONT)
        return vl_fail(err, VL_ERR_UNSUPPORTED,
                       "%s: [render] algorithm = shells composites front to back only: set "
                       "order = front-to-back, or algorithm = raycast for back-to-front",
                       name);
    if (r->width < 1 || r->width > VL_MAX_IMAGE_SIDE || r->height < 1 ||
        r->height > VL_MAX_IMAGE_SIDE)
        return vl_fail(err, VL_ERR_RANGE, "%s: [render] width x height %u x %u: each must be "
                       "in 1..%u pixels", name, r->width, r->height, VL_MAX_IMAGE_SIDE);
    if (r->tile < 1)
        return vl_fail(err, VL_ERR_RANGE, "%s: [render] tile must be at least 1 pixel", name);
    return VL_OK;
}

int vl_scene_check_volume(const vl_scene *s, const vl_raw_volume *raw, const char *name,
                          vl_err *err)
{
    int rc = vl_volume_check_spacing(name, raw->spacing, err);
    if (rc == VL_OK)
        rc = check_data_units(s, raw, name, err);
    if (rc == VL_OK)
        rc = check_camera(s, raw, name, err);
    if (rc == VL_OK)
        rc = check_render(s, name, err);
    return rc;
}
