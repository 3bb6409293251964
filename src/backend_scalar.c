/* The scalar backend: plain C for every CPU (the loops sample one at a time, compositing
 * as they go; the set-up and the cover one pixel, one block at a time). */
#include <math.h>
#include "backend.h"
#include "vl_math.h"

static int scalar_available(void)
{
    return 1;
}

int vl_scalar_setup_ray(const vl_setup_frame *f, uint32_t px, uint32_t py, vl_ray_fx *ray)
{
    return vl_setup_ray_plain(f, px, py, ray, 1);
}

/* The blocks take in the brick's depths where their rays can meet it. */
void vl_scalar_cover_brick(vl_cover_block *cover, uint32_t stride, const vl_cover_brick *b)
{
    for (uint32_t j = b->j0; j <= b->j1; j++) {
        vl_cover_block *c = cover + (size_t)j * stride;
        double kj = (double)(j - b->j0), g0[3];
        for (int a = 0; a < 3; a++)
            g0[a] = b->g00[a] + kj * b->dj[a];
        for (uint32_t i = b->i0; i <= b->i1; i++) {
            double ki = (double)(i - b->i0), lo = -b->reach, hi = b->reach;
            for (int a = 0; a < 3; a++) {
                double g = g0[a] + ki * b->di[a];
                lo = vl_fmax_fast(lo, g - b->h_f[a]);
                hi = vl_fmin_fast(hi, g + b->h_f[a]);
            }
            /* none where no ray of the block meets the brick; float rounding is far
             * inside the voxel of slack */
            int meets = lo <= hi;
            float t0 = meets ? (float)(b->depth + lo - b->slack) : HUGE_VALF;
            float t1 = meets ? (float)(b->depth + hi + b->slack) : -HUGE_VALF;
            c[i].t0 = t0 < c[i].t0 ? t0 : c[i].t0;
            c[i].t1 = t1 > c[i].t1 ? t1 : c[i].t1;
        }
    }
}

const vl_backend vl_backend_scalar = {
    .name = "scalar",
    .available = scalar_available,
    .vector_bits = 0,
    .setup_ray = vl_scalar_setup_ray,
    .cover_brick = vl_scalar_cover_brick,
};
