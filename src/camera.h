/* Camera: where the eye is and which ray each pixel casts, in the volume's physical units. */
#ifndef VL_CAMERA_H
#define VL_CAMERA_H

#include <math.h>
#include <stdint.h>
#include "scene.h"

/*
 * The volume's box is [0, dims*spacing] on each axis; the camera looks at its centre.
 * At azimuth 0, elevation 0 the eye is on the +z side looking along -z, image x = +x,
 * image y = +y (row 0 is the top). Positive azimuth swings the eye about +y towards +x;
 * positive elevation raises it towards +y. The eye direction (from the centre) is
 * (sin az cos el, sin el, cos az cos el); image x stays horizontal unless roll turns the
 * camera about the view direction (positive roll: the picture turns clockwise).
 *
 * Rays: orthographic rays start on the plane through the centre, perpendicular to the
 * view, and t may be negative; perspective rays start at the eye (t >= 0). In both, t is
 * the physical distance along the unit direction, so samples at t = k * step lie on
 * planes (orthographic) or spheres around the eye (perspective).
 *
 * All arithmetic is IEEE double with no library calls (own sine and cosine), so every
 * architecture computes the same rays bit for bit.
 */
typedef struct {
    vl_projection projection;
    uint32_t width, height;
    double box[3]; /* physical size of the volume's box */
    double centre[3];
    double eye[3]; /* perspective: the eye; orthographic: the centre */
    double right[3], up[3], forward[3];
    double pixel;   /* orthographic: physical size of a pixel; perspective: tan per pixel */
    double vox_len; /* the "voxel" length unit: the smallest spacing */
    double t_min;   /* lowest t a ray may have: -inf (ortho) or 0 (perspective) */
} vl_camera;

int vl_camera_setup(vl_camera *cam, const vl_scene_camera *sc, const uint32_t dims[3],
                    const double spacing[3], uint32_t width, uint32_t height);
/* Clip o + t d (t >= t_min) to the box; 1 and [t_in, t_out] if it crosses, else 0. */
int vl_box_clip(const double box[3], const double o[3], const double d[3], double t_min,
                double *t_in, double *t_out);

/* Deterministic sine and cosine of an angle in degrees (same bits on every target). */
double vl_sin_deg(double deg);
double vl_cos_deg(double deg);
double vl_sqrt(double x);

/* Ray of pixel (px, py): origin and unit direction, physical units. (Inline, like the
 * clip below: they run once per ray, and a sparse view's time is largely ray set-up.) */
static inline void vl_camera_ray(const vl_camera *cam, double px, double py, double origin[3],
                                 double dir[3])
{
    double sx = (px + 0.5 - 0.5 * cam->width) * cam->pixel;
    double sy = (0.5 * cam->height - py - 0.5) * cam->pixel;
    if (cam->projection == VL_ORTHOGRAPHIC) {
        for (int i = 0; i < 3; i++) {
            origin[i] = cam->eye[i] + sx * cam->right[i] + sy * cam->up[i];
            dir[i] = cam->forward[i];
        }
        return;
    }
    double len2 = 0;
    for (int i = 0; i < 3; i++) {
        origin[i] = cam->eye[i];
        dir[i] = cam->forward[i] + sx * cam->right[i] + sy * cam->up[i];
        len2 += dir[i] * dir[i];
    }
    double inv = 1.0 / vl_sqrt(len2);
    for (int i = 0; i < 3; i++)
        dir[i] *= inv;
}

/* The same clip with 1 / d given (0 where d is 0), for rays that share a direction. */
static inline int vl_box_clip_inv(const double box[3], const double o[3], const double d[3],
                                  const double inv_d[3], double t_min, double *t_in, double *t_out)
{
    double lo = t_min, hi = HUGE_VAL;
    for (int i = 0; i < 3; i++) {
        if (d[i] == 0) {
            /* parallel to the slab: inside it (faces included) or never */
            if (o[i] < 0 || o[i] > box[i])
                return 0;
            continue;
        }
        double a = (0 - o[i]) * inv_d[i], b = (box[i] - o[i]) * inv_d[i];
        if (a > b) {
            double t = a;
            a = b;
            b = t;
        }
        if (a > lo)
            lo = a;
        if (b < hi)
            hi = b;
    }
    if (!(hi > lo))
        return 0;
    *t_in = lo;
    *t_out = hi;
    return 1;
}

#endif
