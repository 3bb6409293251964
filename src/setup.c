/* Ray set-up in plain C: the frame's constants, and one pixel's ray. */
#include "setup.h"
#include "setup_parts.h"

void vl_setup_frame_init(vl_setup_frame *f, const vl_camera *cam, const uint32_t dims[3],
                         const double sp[3], double step_vox, int jitter)
{
    f->cam = *cam;
    f->jitter = jitter;
    f->step_phys = step_vox * cam->vox_len;
    for (int a = 0; a < 3; a++) {
        f->dims[a] = dims[a];
        f->inv_spacing[a] = 1.0 / sp[a];
    }
    f->inv_step = 1.0 / f->step_phys;
    f->inv_vox_len = 1.0 / cam->vox_len;
    if (cam->projection == VL_ORTHOGRAPHIC)
        direction_terms(f, cam->forward, f->dir_step_q32, f->dir_run_r, f->inv_dir);
    f->lanes_ok = cam->projection == VL_ORTHOGRAPHIC && cam->forward[0] != 0 &&
                  cam->forward[1] != 0 && cam->forward[2] != 0;
    for (int a = 0; a < 4; a++) {
        f->index_hi[a] = a < 3 ? dims[a] + 0.5 : 0.5;
        f->index_inv[a] = a < 3 ? f->inv_spacing[a] : 0;
    }
    f->cover.blocks = NULL;
    f->cover.stride = 0;
    f->cover.on = 0;
}

int vl_setup_ray_plain(const vl_setup_frame *f, uint32_t px, uint32_t py, vl_ray_fx *ray, int cut)
{
    return cut ? setup_ray_with(f, px, py, ray, to_index_q32, 1)
               : setup_ray_with(f, px, py, ray, to_index_q32, 0);
}
