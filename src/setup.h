/* Internal: ray set-up, what a frame's rays share and how a pixel's ray is cut into
 * segments (the plain C one; backends set up several pixels at once, the same bits). */
#ifndef VL_SETUP_H
#define VL_SETUP_H

#include <stdint.h>
#include "camera.h"
#include "cover.h"
#include "raycast.h"

/* The per-frame constants every ray's set-up reads (filled by vl_setup_frame_init). */
typedef struct {
    vl_camera cam;
    uint32_t dims[3]; /* the volume's voxels per axis */
    int jitter;       /* interleaved sampling offsets (render.jitter) */
    double step_phys; /* the step along a ray, physical units */
    /* reciprocals, and an orthographic camera's direction, whose step and clipping
     * terms every ray shares */
    double inv_spacing[3], inv_step, inv_vox_len;
    double inv_dir[3];
    int64_t dir_step_q32[3];
    uint32_t dir_run_r[3];
    double index_hi[4], index_inv[4]; /* per axis (a fourth lane idle): the padded box's
                                       * upper index dims + 0.5, and 1 / spacing */
    /* whether the backends' many-at-once set-ups apply: orthographic, and no zero
     * component in the direction */
    int lanes_ok;
    vl_cover_view cover;
} vl_setup_frame;

/* The frame's constants for camera cam over a volume of dims voxels of spacing sp, at
 * step_vox voxel lengths per step. */
void vl_setup_frame_init(vl_setup_frame *f, const vl_camera *cam, const uint32_t dims[3],
                         const double sp[3], double step_vox, int jitter);

/* Pixel (px, py)'s ray, cut to the cover's depths when cut is set: 0 if it misses the
 * box (plain C; the backends' set_up_ray give the same bits). */
int vl_setup_ray_plain(const vl_setup_frame *f, uint32_t px, uint32_t py, vl_ray_fx *ray, int cut);

/* A miss: no samples, no partial segments, so the pixel is the background. (What the
 * shells loop reads of a ray; the rest is never read when n is 0.) */
static inline void vl_ray_none(vl_ray_fx *ray)
{
    ray->n = 0;
    ray->k0 = 0;
    ray->end_len_q16[0] = ray->end_len_q16[1] = 0;
    for (int a = 0; a < 3; a++) {
        ray->pos_q32[a] = ray->step_q32[a] = 0;
        ray->run_r[a] = 0;
    }
}

#endif
