/* Scene defaults: the one place where every default value is chosen. */
#include <string.h>
#include "scene.h"

void vl_scene_defaults(vl_scene *s)
{
    memset(s, 0, sizeof *s);
    s->volume.endian = VL_ENDIAN_LITTLE;
    s->volume.spacing[0] = s->volume.spacing[1] = s->volume.spacing[2] = 1.0;
    s->volume.slope = 1.0;

    s->transfer.unit_vox = 1.0;

    s->camera.projection = VL_ORTHOGRAPHIC;
    s->camera.distance_fit = 1;
    s->camera.fov_deg = 30.0;
    s->camera.pixel_size_fit = 1;

    s->render.width = 256;
    s->render.height = 256;
    s->render.step_vox = 0.125;
    s->render.interpolation = VL_TRILINEAR;
    s->render.order = VL_FRONT_TO_BACK;
    s->render.termination = 0.002;
    s->render.tile = 32;
    s->render.threads = 0;
    s->render.format = VL_RGB888;
    s->render.algorithm = VL_RAYCAST;
    s->render.precision = VL_PRECISION_HIGH;
    s->render.skip_empty = 1;
    s->render.simd = 1;
    s->render.ray_stride = 1;

    s->effects.ambient = 0.3;
    s->effects.diffuse = 0.7;
    s->effects.specular = 0.2;
    s->effects.shininess = 20.0;
    s->effects.albedo = 0.5;
    s->effects.light_direction[2] = -1.0;
    s->effects.light_color[0] = s->effects.light_color[1] = s->effects.light_color[2] = 1.0;
    s->effects.gradient_bits = 8;
    s->effects.light_grid = 2;
}

const char *vl_format_name(vl_format f)
{
    switch (f) {
    case VL_GREY8:
        return "grey8";
    case VL_RGB888:
        return "rgb888";
    case VL_RGB565:
        return "rgb565";
    case VL_XRGB8888:
        return "xrgb8888";
    }
    return "?";
}
