/* Footprints: the pixels a box in the volume projects onto, under the frame's camera.
 * The projection of a box is the convex hull of its eight corners' projections, so the
 * rays that can cross it are those whose pixel lies in the corners' bounding rectangle. */
#include "footprint.h"

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

int vl_camera_box_footprint(const vl_camera *cam, const double lo[3], const double hi[3],
                            vl_area *out)
{
    double x_min = HUGE_VAL, x_max = -HUGE_VAL, y_min = HUGE_VAL, y_max = -HUGE_VAL;
    for (int c = 0; c < 8; c++) {
        double p[3], d[3];
        for (int i = 0; i < 3; i++) {
            p[i] = (c >> i & 1) ? hi[i] : lo[i];
            d[i] = p[i] - cam->eye[i];
        }
        double sx = dot3(d, cam->right), sy = dot3(d, cam->up);
        if (cam->projection == VL_PERSPECTIVE) {
            /* a corner at or behind the eye's plane: the box may surround the eye */
            double z = dot3(d, cam->forward);
            if (!(z > 1e-9 * cam->vox_len))
                return -1;
            sx /= z;
            sy /= z;
        }
        /* inverse of vl_camera_ray's pixel centre: sx = (px + 0.5 - w / 2) * pixel */
        double px = sx / cam->pixel + 0.5 * cam->width - 0.5;
        double py = 0.5 * cam->height - 0.5 - sy / cam->pixel;
        x_min = px < x_min ? px : x_min;
        x_max = px > x_max ? px : x_max;
        y_min = py < y_min ? py : y_min;
        y_max = py > y_max ? py : y_max;
    }
    /* a pixel of margin on each side covers the rounding of the projection */
    x_min = floor(x_min) - 1;
    y_min = floor(y_min) - 1;
    x_max = ceil(x_max) + 1;
    y_max = ceil(y_max) + 1;
    if (x_max < 0 || y_max < 0 || x_min > cam->width - 1.0 || y_min > cam->height - 1.0)
        return 0;
    uint32_t x0 = x_min < 0 ? 0 : (uint32_t)x_min, y0 = y_min < 0 ? 0 : (uint32_t)y_min;
    uint32_t x1 = x_max > cam->width - 1.0 ? cam->width - 1 : (uint32_t)x_max;
    uint32_t y1 = y_max > cam->height - 1.0 ? cam->height - 1 : (uint32_t)y_max;
    out->x = x0;
    out->y = y0;
    out->width = x1 - x0 + 1;
    out->height = y1 - y0 + 1;
    return 1;
}

void vl_slices_sample_box(const uint32_t dims[3], const double spacing[3], uint32_t z0, uint32_t z1,
                          double lo[3], double hi[3])
{
    for (int i = 0; i < 2; i++) {
        lo[i] = 0;
        hi[i] = dims[i] * spacing[i];
    }
    /* voxel z is centred at (z + 1/2) s; samples within one voxel of it read it */
    double a = ((double)z0 - 0.5) * spacing[2], b = ((double)z1 + 1.5) * spacing[2];
    double top = dims[2] * spacing[2];
    lo[2] = a < 0 ? 0 : a;
    hi[2] = b > top ? top : b;
}
