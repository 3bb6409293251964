/* Camera placement and per-pixel rays, computed identically on every architecture. */
#include <math.h>
#include "camera.h"
#include "vl_error.h"

#define VL_PI 3.14159265358979323846

/* Taylor series on |x| <= pi/4 (radians): the last term is below 1e-17. */
static double sin_small(double x)
{
    double x2 = x * x, term = x, sum = x;
    for (int k = 1; k <= 9; k++) {
        term = -term * x2 / (double)((2 * k) * (2 * k + 1));
        sum += term;
    }
    return sum;
}

static double cos_small(double x)
{
    double x2 = x * x, term = 1.0, sum = 1.0;
    for (int k = 1; k <= 9; k++) {
        term = -term * x2 / (double)((2 * k - 1) * (2 * k));
        sum += term;
    }
    return sum;
}

/* Reduction in degrees is exact for the quadrant and octant steps, so 90, 180 and
 * 270 degrees give exact zeros and ones. */
static void sincos_deg(double deg, double *s, double *c)
{
    double r = fmod(deg, 360.0);
    if (r < 0)
        r += 360.0;
    int quadrant = (int)(r / 90.0);
    if (quadrant > 3)
        quadrant = 3;
    double x = r - 90.0 * quadrant; /* 0 <= x < 90 */
    double sx, cx;
    if (x <= 45.0) {
        sx = sin_small(x * (VL_PI / 180.0));
        cx = cos_small(x * (VL_PI / 180.0));
    } else {
        sx = cos_small((90.0 - x) * (VL_PI / 180.0));
        cx = sin_small((90.0 - x) * (VL_PI / 180.0));
    }
    switch (quadrant) {
    case 0:
        *s = sx;
        *c = cx;
        break;
    case 1:
        *s = cx;
        *c = -sx;
        break;
    case 2:
        *s = -sx;
        *c = -cx;
        break;
    default:
        *s = -cx;
        *c = sx;
        break;
    }
}

double vl_sin_deg(double deg)
{
    double s, c;
    sincos_deg(deg, &s, &c);
    return s;
}

double vl_cos_deg(double deg)
{
    double s, c;
    sincos_deg(deg, &s, &c);
    return c;
}

double vl_sqrt(double x)
{
    return sqrt(x); /* IEEE 754 requires a correctly rounded square root */
}

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

int vl_camera_setup(vl_camera *cam, const vl_scene_camera *sc, const uint32_t dims[3],
                    const double spacing[3], uint32_t width, uint32_t height)
{
    if (!width || !height)
        return VL_ERR_ARG;
    double sa, ca, se, ce;
    sincos_deg(sc->azimuth_deg, &sa, &ca);
    sincos_deg(sc->elevation_deg, &se, &ce);

    cam->projection = sc->projection;
    cam->width = width;
    cam->height = height;
    cam->vox_len = spacing[0];
    double diameter2 = 0;
    for (int i = 0; i < 3; i++) {
        if (!(spacing[i] > 0) || !dims[i])
            return VL_ERR_ARG;
        if (spacing[i] < cam->vox_len)
            cam->vox_len = spacing[i];
        cam->box[i] = dims[i] * spacing[i];
        cam->centre[i] = 0.5 * cam->box[i];
        diameter2 += cam->box[i] * cam->box[i];
    }
    double radius = 0.5 * vl_sqrt(diameter2);

    double back[3] = {sa * ce, se, ca * ce}; /* from the centre towards the eye */
    for (int i = 0; i < 3; i++)
        cam->forward[i] = -back[i];
    cam->right[0] = ca;
    cam->right[1] = 0;
    cam->right[2] = -sa;
    cross(cam->right, cam->forward, cam->up);
    if (sc->roll_deg != 0) {
        /* positive roll turns the camera counter-clockwise, so the picture turns clockwise */
        double sr, cr, right[3], up[3];
        sincos_deg(sc->roll_deg, &sr, &cr);
        for (int i = 0; i < 3; i++) {
            right[i] = cr * cam->right[i] + sr * cam->up[i];
            up[i] = cr * cam->up[i] - sr * cam->right[i];
        }
        for (int i = 0; i < 3; i++) {
            cam->right[i] = right[i];
            cam->up[i] = up[i];
        }
    }

    uint32_t shorter = width < height ? width : height;
    if (sc->projection == VL_ORTHOGRAPHIC) {
        cam->pixel = sc->pixel_size_fit ? 2.0 * radius / shorter
                                        : sc->pixel_size_vox * cam->vox_len;
        if (!(cam->pixel > 0))
            return VL_ERR_ARG;
        for (int i = 0; i < 3; i++)
            cam->eye[i] = cam->centre[i];
        cam->t_min = -HUGE_VAL;
    } else {
        if (!(sc->fov_deg > 0 && sc->fov_deg < 180))
            return VL_ERR_ARG;
        double tan_half = vl_sin_deg(0.5 * sc->fov_deg) / vl_cos_deg(0.5 * sc->fov_deg);
        cam->pixel = 2.0 * tan_half / height;
        double distance = sc->distance;
        if (sc->distance_fit) {
            /* the bounding sphere touches the narrower side of the view cone */
            double t = tan_half * shorter / height;
            distance = radius * vl_sqrt(1.0 + t * t) / t;
        }
        if (!(distance >= 0))
            return VL_ERR_ARG;
        for (int i = 0; i < 3; i++)
            cam->eye[i] = cam->centre[i] + distance * back[i];
        cam->t_min = 0;
    }
    return VL_OK;
}

int vl_box_clip(const double box[3], const double o[3], const double d[3], double t_min,
                double *t_in, double *t_out)
{
    double inv_d[3];
    for (int i = 0; i < 3; i++)
        inv_d[i] = d[i] != 0 ? 1.0 / d[i] : 0;
    return vl_box_clip_inv(box, o, d, inv_d, t_min, t_in, t_out);
}
