/* Internal to the set-up implementations (setup.c and the backends): the pieces of a
 * ray's set-up that every way of setting it up shares, inline so that each is compiled
 * into its caller for its own instruction set. */
#ifndef VL_SETUP_PARTS_H
#define VL_SETUP_PARTS_H

#include <string.h>
#include "setup.h"
#include "vl_math.h"

static inline int64_t to_q32(double x)
{
    return (int64_t)vl_floor_fast(x * 4294967296.0 + 0.5);
}

/* Padded voxel-index coordinate of a physical point: voxel i's centre is at i + 1. (Inlined:
 * three per ray, a fifth of a sparse view's time went into ray setup.) */
static inline __attribute__((always_inline)) void to_index_q32(const vl_setup_frame *f,
                                                               const double o[3], const double d[3],
                                                               double t, int64_t out[3])
{
    const uint32_t *dims = f->dims;
    for (int a = 0; a < 3; a++) {
        double u = (o[a] + t * d[a]) * f->inv_spacing[a] + 0.5;
        /* the box spans [0.5, dims + 0.5]: rounding must not leave the padding */
        double hi = dims[a] + 0.5;
        u = u < 0.5 ? 0.5 : u > hi ? hi : u;
        out[a] = to_q32(u);
    }
}
static inline uint32_t len_to_q16(double len_phys, double inv_vox_len)
{
    double q = len_phys * inv_vox_len * 65536.0 + 0.5;
    return q < 1 ? 0 : q > 4294967295.0 ? 0xffffffffu : (uint32_t)q;
}

/* Interleaved sampling: a fixed 4x4 pattern of offsets (in steps) against wood grain. */
static inline double jitter_offset(uint32_t px, uint32_t py)
{
    static const uint8_t order[4][4] = {
        {0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};
    return (order[py & 3][px & 3] + 0.5) / 16.0;
}

/* What a ray needs of its direction: the step in Q32 with its run reciprocals (see
 * vl_ray_fx), and 1 / d for clipping. */
static inline void direction_terms(const vl_setup_frame *f, const double d[3], int64_t step_q32[3],
                                   uint32_t run_r[3], double inv_d[3])
{
    for (int a = 0; a < 3; a++) {
        step_q32[a] = to_q32(f->step_phys * d[a] * f->inv_spacing[a]);
        /* rounded down, and one less for the division's own rounding */
        double ad = fabs((double)step_q32[a]), q = ad ? 281474976710656.0 / ad : 0;
        run_r[a] = !ad || q >= 4294967296.0 ? 0xffffffffu : (uint32_t)q - (q >= 1);
        inv_d[a] = d[a] != 0 ? 1.0 / d[a] : 0;
    }
}

typedef void index_fn(const vl_setup_frame *f, const double o[3], const double d[3], double t,
                      int64_t out[3]);

/* The range of shells [kf, kl] that pixel (px, py)'s cover block can see (with a cover):
 * sample k sits at depth (k + j) h, so kf is the first at or beyond the block's t0, kl
 * the last at or before its t1. */
static inline __attribute__((always_inline)) void cover_shells(const vl_setup_frame *f, uint32_t px,
                                                               uint32_t py, double j, double *kf,
                                                               double *kl)
{
    const vl_cover_block *c = vl_cover_at(&f->cover, px, py);
    *kf = vl_ceil_fast((double)c->t0 * f->inv_step - j);
    *kl = vl_floor_fast((double)c->t1 * f->inv_step - j);
}

/*
 * A ray's interior samples ka .. kb (kb >= ka), the first at pos (on axis a, pos[a *
 * stride]), less those outside the cover's shells [kf, kl]: they lie in no visible
 * brick, so they are invisible and leaving them out gives the same bits. The samples
 * left are the same ones, from pos moved on in fixed point as the loops would move it.
 * (The partial segments stay: they are sampled only where visible anyway.)
 */
static inline __attribute__((always_inline)) void set_interior(const vl_setup_frame *f,
                                                               vl_ray_fx *ray, double ka, double kb,
                                                               double kf, double kl,
                                                               const int64_t *pos, size_t stride)
{
    double lo = kf > ka ? kf : ka, hi = kl < kb ? kl : kb;
    int64_t k = 0;
    if (hi >= lo) {
        ray->n = (uint32_t)(hi - lo + 1);
        k = (int64_t)(lo - ka);
    } else {
        ray->n = 0;
    }
    ray->k0 = (int64_t)ka + k;
    for (int a = 0; a < 3; a++) {
        ray->pos_q32[a] = pos[a * stride] + k * f->dir_step_q32[a];
        ray->step_q32[a] = f->dir_step_q32[a];
        ray->run_r[a] = f->dir_run_r[a];
    }
}

/* Splits pixel (px, py)'s ray into partial and interior segments. 0 if it misses. The
 * voxel indices come from to_index (either kind: the same bits). */
static inline __attribute__((always_inline)) int setup_ray_with(const vl_setup_frame *f,
                                                                uint32_t px, uint32_t py,
                                                                vl_ray_fx *ray, index_fn *to_index,
                                                                int cut)
{
    double o[3], d[3], t_in, t_out, inv_d[3];
    int64_t step_q32[3];
    uint32_t run_r[3];
    vl_camera_ray(&f->cam, px, py, o, d);
    if (f->cam.projection == VL_ORTHOGRAPHIC) {
        memcpy(step_q32, f->dir_step_q32, sizeof step_q32);
        memcpy(run_r, f->dir_run_r, sizeof run_r);
        memcpy(inv_d, f->inv_dir, sizeof inv_d);
    } else {
        direction_terms(f, d, step_q32, run_r, inv_d);
    }
    if (!vl_box_clip_inv(f->cam.box, o, d, inv_d, f->cam.t_min, &t_in, &t_out))
        return 0;
    double h = f->step_phys, j = f->jitter ? jitter_offset(px, py) : 0.0;
    /* interior samples k sit at (k + j) h and own [(k + j - 1/2) h, (k + j + 1/2) h],
     * entirely inside [t_in, t_out] */
    double ka = vl_ceil_fast(t_in * f->inv_step - j + 0.5);
    double kb = vl_floor_fast(t_out * f->inv_step - j - 0.5);
    double front_end, back_start;
    if (kb >= ka) {
        front_end = (ka + j - 0.5) * h;
        back_start = (kb + j + 0.5) * h;
        int64_t pos[3];
        to_index(f, o, d, (ka + j) * h, pos);
        if (cut && f->cover.on) {
            double kf, kl;
            cover_shells(f, px, py, j, &kf, &kl);
            set_interior(f, ray, ka, kb, kf, kl, pos, 1);
        } else {
            ray->n = (uint32_t)(kb - ka + 1);
            ray->k0 = (int64_t)ka;
            memcpy(ray->pos_q32, pos, sizeof pos);
            memcpy(ray->step_q32, step_q32, sizeof step_q32);
            memcpy(ray->run_r, run_r, sizeof run_r);
        }
    } else {
        /* no interior sample: one cell boundary inside, or the whole ray within a cell */
        front_end = back_start = kb == ka - 1 ? (ka + j - 0.5) * h : t_out;
        vl_ray_none(ray);
    }
    if (front_end > t_out)
        front_end = t_out;
    if (back_start < t_in)
        back_start = t_in;
    ray->end_len_q16[0] = len_to_q16(front_end - t_in, f->inv_vox_len);
    ray->end_len_q16[1] = len_to_q16(t_out - back_start, f->inv_vox_len);
    to_index(f, o, d, 0.5 * (t_in + front_end), ray->end_pos_q32[0]);
    to_index(f, o, d, 0.5 * (back_start + t_out), ray->end_pos_q32[1]);
    return 1;
}

/* What the lanes of a many-at-once set-up leave for their rays: per lane (l), the
 * shells ka .. kb, the cover's kf .. kl, the partial segments' lengths, and on axis a
 * the positions at [a * lanes + l]. */
typedef struct {
    double ka[8], kb[8], kf[8], kl[8], lin[8], lout[8];
    const int64_t *pos, *front, *back;
} lane_terms;

/* The cover blocks' depths t0, t1 for pixels px .. px + lanes - 1 of row py. */
static inline void cover_lanes(const vl_setup_frame *f, uint32_t px, uint32_t py, int lanes,
                               float *t0, float *t1)
{
    for (int l = 0; l < lanes; l++) {
        const vl_cover_block *c = vl_cover_at(&f->cover, px + (uint32_t)l, py);
        t0[l] = c->t0;
        t1[l] = c->t1;
    }
}

/* The rays of the lanes that hit, as setup_ray_with stores them. */
static inline __attribute__((always_inline)) void store_lanes(const vl_setup_frame *f,
                                                              vl_ray_fx *const *ray, unsigned hits,
                                                              int lanes, const lane_terms *lt)
{
    for (int l = 0; l < lanes; l++) {
        if (!(hits >> l & 1))
            continue;
        vl_ray_fx *ray_l = ray[l];
        if (lt->kb[l] >= lt->ka[l]) {
            if (f->cover.on) {
                set_interior(f, ray_l, lt->ka[l], lt->kb[l], lt->kf[l], lt->kl[l], lt->pos + l,
                             (size_t)lanes);
            } else {
                ray_l->n = (uint32_t)(lt->kb[l] - lt->ka[l] + 1);
                ray_l->k0 = (int64_t)lt->ka[l];
                for (int a = 0; a < 3; a++) {
                    ray_l->pos_q32[a] = lt->pos[a * lanes + l];
                    ray_l->step_q32[a] = f->dir_step_q32[a];
                    ray_l->run_r[a] = f->dir_run_r[a];
                }
            }
        } else {
            vl_ray_none(ray_l);
        }
        ray_l->end_len_q16[0] = len_to_q16(lt->lin[l], f->inv_vox_len);
        ray_l->end_len_q16[1] = len_to_q16(lt->lout[l], f->inv_vox_len);
        for (int a = 0; a < 3; a++) {
            ray_l->end_pos_q32[0][a] = lt->front[a * lanes + l];
            ray_l->end_pos_q32[1][a] = lt->back[a * lanes + l];
        }
    }
}

#endif
