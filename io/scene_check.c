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
                       name, s->volume.slope, s->volume.intercept, raw->data_min, raw->data_max, a,
                       b, VL_DATA_ABS_MAX, VL_DATA_ABS_MAX);
    return VL_OK;
}

static int check_camera(const vl_scene *s, const vl_raw_volume *raw, const char *name, vl_err *err)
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
        return vl_fail(err, VL_ERR_RANGE,
                       "%s: [render] width x height %u x %u: each must be "
                       "in 1..%u pixels",
                       name, r->width, r->height, VL_MAX_IMAGE_SIDE);
    if (r->tile < 1)
        return vl_fail(err, VL_ERR_RANGE, "%s: [render] tile must be at least 1 pixel", name);
    return VL_OK;
}

static int out_of(double v, double lo, double hi)
{
    return !(v >= lo && v <= hi);
}

/* The [effects] ranges of the parser; a key name, and its value in *v, or NULL. */
static const char *effects_out_of_range(const vl_scene_effects *e, double *v)
{
    const double *d = e->light_direction;
    if (out_of(e->ambient, 0, VL_EFFECT_WEIGHT_MAX))
        return *v = e->ambient, "[effects] ambient";
    if (out_of(e->diffuse, 0, VL_EFFECT_WEIGHT_MAX))
        return *v = e->diffuse, "[effects] diffuse";
    if (out_of(e->specular, 0, VL_EFFECT_WEIGHT_MAX))
        return *v = e->specular, "[effects] specular";
    if (out_of(e->shininess, VL_EFFECT_SHININESS_MIN, VL_EFFECT_SHININESS_MAX))
        return *v = e->shininess, "[effects] shininess";
    if (out_of(e->albedo, 0, 1))
        return *v = e->albedo, "[effects] albedo";
    if (!(e->anisotropy > -1 && e->anisotropy < 1))
        return *v = e->anisotropy, "[effects] anisotropy";
    for (int k = 0; k < 3; k++) {
        if (out_of(d[k], -VL_EFFECT_DIRECTION_MAX, VL_EFFECT_DIRECTION_MAX))
            return *v = d[k], "[effects] light_direction";
        if (out_of(e->light_color[k], 0, VL_EFFECT_LIGHT_MAX))
            return *v = e->light_color[k], "[effects] light_color";
    }
    *v = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(*v >= VL_EFFECT_DIRECTION_MIN_LEN))
        return "[effects] light_direction's length";
    if (e->gradient_bits < VL_EFFECT_GRADIENT_BITS_MIN ||
        e->gradient_bits > VL_EFFECT_GRADIENT_BITS_MAX)
        return *v = e->gradient_bits, "[effects] gradient_bits";
    if (e->light_grid != 1 && e->light_grid != 2 && e->light_grid != 4)
        return *v = e->light_grid, "[effects] light_grid";
    return NULL;
}

/* The effects are defined for front-to-back trilinear ray casting only: the reference
 * shades with the gradient of the trilinear field and integrates along rays, so any other
 * path would measure something else. */
int vl_scene_check_effects(const vl_scene *s, const char *name, vl_err *err)
{
    const vl_scene_effects *e = &s->effects;
    const vl_scene_render *r = &s->render;
    const char *need = NULL;
    if (!e->shading && !e->scattering && !e->gradient_opacity)
        return VL_OK;
    if (e->gradient_opacity && !e->shading)
        return vl_fail(err, VL_ERR_UNSUPPORTED,
                       "%s: [effects] gradient_opacity needs shading = on (the gradient is "
                       "computed for shading)",
                       name);
    if (e->scattering && s->camera.projection != VL_ORTHOGRAPHIC)
        return vl_fail(err, VL_ERR_UNSUPPORTED,
                       "%s: [effects] scattering needs camera.projection = orthographic", name);
    if (r->algorithm != VL_RAYCAST)
        need = "render.algorithm = raycast";
    else if (r->order != VL_FRONT_TO_BACK)
        need = "render.order = front-to-back";
    else if (r->interpolation != VL_TRILINEAR)
        need = "render.interpolation = trilinear";
    else if (r->preintegrated)
        need = "render.preintegrated = off";
    else if (r->precision != VL_PRECISION_HIGH)
        need = "render.precision = high";
    if (need)
        return vl_fail(err, VL_ERR_UNSUPPORTED,
                       "%s: [effects] shading and scattering need %s "
                       "(or switch the effects off)",
                       name, need);
    return VL_OK;
}

/* The parser's ranges again, for scenes made in code (the kiosk's knob mapping, tests):
 * the renderers rely on them whoever filled the struct. */
int vl_scene_check_values(const vl_scene *s, const char *name, vl_err *err)
{
    const vl_scene_transfer *t = &s->transfer;
    const vl_scene_camera *c = &s->camera;
    const vl_scene_render *r = &s->render;
    const char *key = NULL;
    double v = 0;
    if (out_of(s->volume.slope, VL_SLOPE_MIN, VL_SLOPE_MAX))
        key = "[volume] slope", v = s->volume.slope;
    else if (out_of(s->volume.intercept, -VL_DATA_ABS_MAX, VL_DATA_ABS_MAX))
        key = "[volume] intercept", v = s->volume.intercept;
    else if (out_of(t->unit_vox, VL_UNIT_VOX_MIN, VL_UNIT_VOX_MAX))
        key = "[transfer] unit", v = t->unit_vox;
    else if (out_of(c->azimuth_deg, -VL_ANGLE_MAX_DEG, VL_ANGLE_MAX_DEG))
        key = "[camera] azimuth", v = c->azimuth_deg;
    else if (out_of(c->elevation_deg, -VL_ANGLE_MAX_DEG, VL_ANGLE_MAX_DEG))
        key = "[camera] elevation", v = c->elevation_deg;
    else if (out_of(c->roll_deg, -VL_ANGLE_MAX_DEG, VL_ANGLE_MAX_DEG))
        key = "[camera] roll", v = c->roll_deg;
    else if (out_of(c->fov_deg, VL_FOV_MIN_DEG, 180) || c->fov_deg == 180)
        key = "[camera] fov", v = c->fov_deg;
    else if (!c->pixel_size_fit && out_of(c->pixel_size_vox, VL_PIXEL_VOX_MIN, VL_PIXEL_VOX_MAX))
        key = "[camera] pixel_size", v = c->pixel_size_vox;
    else if (!c->distance_fit && out_of(c->distance, 0, HUGE_VAL))
        key = "[camera] distance", v = c->distance;
    else if (out_of(r->step_vox, 1.0 / 1024, 1024))
        key = "[render] step", v = r->step_vox;
    else if (out_of(r->termination, 0, 1) || r->termination == 1)
        key = "[render] termination", v = r->termination;
    else
        key = effects_out_of_range(&s->effects, &v);
    if (key)
        return vl_fail(err, VL_ERR_RANGE, "%s: %s %g is outside its range (docs/scene-format.md)",
                       name, key, v);
    if (t->n_points < 0 || t->n_points > VL_TF_MAX_POINTS)
        return vl_fail(err, VL_ERR_RANGE, "%s: [transfer] %d points, not 0..%d", name, t->n_points,
                       VL_TF_MAX_POINTS);
    for (int i = 0; i < t->n_points; i++) {
        const vl_tf_point *p = &t->points[i];
        if (out_of(p->value, -VL_DATA_ABS_MAX, VL_DATA_ABS_MAX) || out_of(p->r, 0, 1) ||
            out_of(p->g, 0, 1) || out_of(p->b, 0, 1) || out_of(p->opacity, 0, 1))
            return vl_fail(err, VL_ERR_RANGE,
                           "%s: [transfer] point %d (%g %g %g %g %g) is "
                           "outside -%g..%g data units or 0..1",
                           name, i + 1, p->value, p->r, p->g, p->b, p->opacity, VL_DATA_ABS_MAX,
                           VL_DATA_ABS_MAX);
        if (i > 0 && p->value < t->points[i - 1].value)
            return vl_fail(err, VL_ERR_FORMAT,
                           "%s: [transfer] point %d's value %g is below "
                           "the one before",
                           name, i + 1, p->value);
    }
    for (int k = 0; k < 3; k++)
        if (out_of(r->background[k], 0, 1))
            return vl_fail(err, VL_ERR_RANGE, "%s: [render] background %g is outside 0..1", name,
                           r->background[k]);
    return VL_OK;
}

int vl_scene_check_volume(const vl_scene *s, const vl_raw_volume *raw, const char *name,
                          vl_err *err)
{
    int rc = vl_scene_check_values(s, name, err);
    if (rc == VL_OK)
        rc = vl_volume_check_spacing(name, raw->spacing, err);
    if (rc == VL_OK)
        rc = check_data_units(s, raw, name, err);
    if (rc == VL_OK)
        rc = check_camera(s, raw, name, err);
    if (rc == VL_OK)
        rc = check_render(s, name, err);
    if (rc == VL_OK)
        rc = vl_scene_check_effects(s, name, err);
    return rc;
}
