/* Shared helpers of the numerical hard cases: rendering at a preset, range checks, the
 * tolerance of each preset's formats, and a double-precision integrator of the
 * brightness equation along a known ray. Core only, so it runs under qemu-user too. */
#ifndef NUM_UTIL_H
#define NUM_UTIL_H

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "vl_test.h"
#include "camera.h"
#include "render.h"
#include "scene.h"
#include "volume.h"

#define NUM_MAX_SIDE 64
#define NUM_PRESETS 3
/* Output values must lie in [0, 1 + NUM_OVER]: a float image is not clamped, so anything
 * above is an accumulator that overshot, and a wrapped one shows up far below. */
#define NUM_OVER 1e-6
#define NUM_ONE_255 (1.0 / 255.0)

static inline vl_precision num_preset(int i)
{
    return i == 0 ? VL_PRECISION_FAST : i == 1 ? VL_PRECISION_BALANCED : VL_PRECISION_HIGH;
}

static inline const char *num_preset_name(int i)
{
    return i == 0 ? "fast" : i == 1 ? "balanced" : "high";
}

/*
 * One LSB of a preset's compositing formats: fast and balanced keep opacity, colour and
 * transmittance in Q15, high in Q30.
 */
static inline double num_lsb(int preset)
{
    return preset == 2 ? 1.0 / 1073741824.0 : 1.0 / 32768.0;
}

/*
 * Rounding budget of a ray of n segments. Per segment, front to back, the colour picks
 * up at most: half an LSB from the step opacity's quantisation (it scales the
 * transmittance of everything behind, which contributes at most 1), half from the
 * premultiplied colour's, half from T * ca and half from T * (1 - a): 2 LSB. Back to
 * front has the same count. The background conversion and its product add 1 LSB, and
 * the integer 1 - exp(-x) of the two partial segments is accurate to 4 LSB each:
 * (2 n + 10) LSB in all.
 */
static inline double num_tol_round(int preset, double n_segments)
{
    return (2.0 * n_segments + 10.0) * num_lsb(preset);
}

/* Trilinear weights: fast keeps 8 fraction bits, balanced and high 15. */
static inline int num_weight_bits(int preset)
{
    return preset == 0 ? 8 : 15;
}

/* Half the spacing of the transfer table's entries in q16 units (src/precision.h): fast
 * has an entry every 64, balanced and high every 16; lookups take the nearest. */
static inline double num_table_half(int preset)
{
    return preset == 0 ? 32 : 8;
}

/*
 * How far a trilinear sample's classified value may be from the exact interpolation, in
 * data units: the position's weight keeps num_weight_bits bits (< 1 LSB per axis, plus
 * 2^-16 voxel for the Q32 position and its accumulated steps), times the largest voxel
 * difference, on each of the three axes; the three levels of rounded lerps add 1.5 units
 * of the value map and the transfer table's nearest entry num_table_half.
 */
static inline double num_dv(int preset, double max_diff_data, double map_scale)
{
    double w = 1.0 / (double)(1 << num_weight_bits(preset)) + 1.0 / 65536.0;
    return 3.0 * max_diff_data * w + (1.5 + num_table_half(preset)) * map_scale;
}

/* ---- a small named check that keeps the worst error per preset ---------------------- */

typedef struct {
    const char *name;
    double worst[NUM_PRESETS];
    double tol[NUM_PRESETS]; /* largest tolerance used */
    int fails[NUM_PRESETS];
    long checks[NUM_PRESETS];
} num_case;

static inline void num_case_begin(num_case *c, const char *name)
{
    memset(c, 0, sizeof *c);
    c->name = name;
}

/* The float image rounds each Q30/Q15 value once more: half an ulp of a float in [0.5, 1). */
#define NUM_FLOAT_ROUND (1.0 / 16777216.0)

static inline int num_expect_va(num_case *c, int p, double got, double want, double tol,
                                const char *fmt, va_list ap)
{
    double err = fabs(got - want);
    tol += NUM_FLOAT_ROUND;
    if (isnan(got))
        err = INFINITY;
    c->checks[p]++;
    if (err > c->worst[p])
        c->worst[p] = err;
    if (tol > c->tol[p])
        c->tol[p] = tol;
    if (err <= tol)
        return 1;
    if (c->fails[p]++ < 6) {
        fprintf(stderr, "FAIL %s [%s]: got %.9g want %.9g err %.3g tol %.3g: ", c->name,
                num_preset_name(p), got, want, err, tol);
        vfprintf(stderr, fmt, ap);
        fputc('\n', stderr);
    }
    vl_test_failures++;
    return 0;
}

/* |got - want| <= tol (+ the float image's rounding), counted for preset p; fmt says
 * where on failure (first 6 per case and preset). The default preset must be within
 * 1/255 on every case, whatever the derived bound: its tolerance is capped there. */
static inline int num_expect(num_case *c, int p, double got, double want, double tol,
                             const char *fmt, ...)
{
    va_list ap;
    if (p == 2 && tol > NUM_ONE_255)
        tol = NUM_ONE_255;
    va_start(ap, fmt);
    int ok = num_expect_va(c, p, got, want, tol, fmt, ap);
    va_end(ap);
    return ok;
}

/* The same without the cap (a tolerance that includes a computed discretisation error). */
static inline int num_expect_uncapped(num_case *c, int p, double got, double want, double tol,
                                      const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int ok = num_expect_va(c, p, got, want, tol, fmt, ap);
    va_end(ap);
    return ok;
}

/* A failed invariant (range, monotonicity) without a numeric tolerance. */
static inline void num_fail(num_case *c, int p, const char *fmt, ...)
{
    c->checks[p]++;
    if (c->fails[p]++ < 6) {
        va_list ap;
        fprintf(stderr, "FAIL %s [%s]: ", c->name, num_preset_name(p));
        va_start(ap, fmt);
        vfprintf(stderr, fmt, ap);
        va_end(ap);
        fputc('\n', stderr);
    }
    vl_test_failures++;
}

static inline void num_case_end(const num_case *c)
{
    for (int p = 0; p < NUM_PRESETS; p++)
        printf("%-28s %-8s worst %.3g  tol %.3g  checks %ld  failed %d\n", c->name,
               num_preset_name(p), c->worst[p], c->tol[p], c->checks[p], c->fails[p]);
}

/* No NaN, no infinity, nothing below 0 or above 1 + NUM_OVER in a float image. */
static inline void num_check_range(num_case *c, int p, const float *img, size_t n_floats)
{
    for (size_t i = 0; i < n_floats; i++) {
        float v = img[i];
        c->checks[p]++;
        if (!(v >= 0.0f && v <= 1.0 + NUM_OVER)) {
            num_fail(c, p, "value %.9g out of [0, 1] at pixel %zu channel %zu", (double)v, i / 3,
                     i % 3);
            return;
        }
    }
}

/* ---- volumes, scenes, rendering ------------------------------------------------------ */

static inline vl_volume *num_volume(const uint32_t dims[3], const double spacing[3],
                                    vl_value_map map, const void *data, vl_sample_type type)
{
    vl_volume *v = NULL;
    if (vl_volume_create(&v, dims, spacing, map) != 0)
        return NULL;
    if (vl_volume_put_all(v, data, type) != 0) {
        vl_volume_destroy(v);
        return NULL;
    }
    return v;
}

/* Defaults, a w x h image, no early termination, the preset. */
static inline void num_scene(vl_scene *s, uint32_t w, uint32_t h, int preset)
{
    vl_scene_defaults(s);
    s->render.width = w;
    s->render.height = h;
    s->render.termination = 0;
    s->render.tile = 16;
    s->render.precision = num_preset(preset);
}

/* Renders every tile and reads the linear float image (w * h * 3). 0 on success. */
static inline int num_render(const vl_volume *v, const vl_scene *s, float *rgb)
{
    vl_renderer *r = NULL;
    if (vl_renderer_create(&r, v, s->render.width, s->render.height) != 0)
        return -1;
    int rc = vl_renderer_prepare(r, s);
    if (rc == 0) {
        for (uint32_t t = 0; t < vl_renderer_tile_count(r); t++)
            vl_renderer_render_tile(r, t);
        vl_renderer_read_float(r, rgb);
    }
    vl_renderer_destroy(r);
    return rc;
}

/* ---- geometry in double --------------------------------------------------------------- */

/* The box [0, box] (faces included) against o + t d, t >= t_min. 1 with [t0, t1] if hit. */
static inline int num_clip(const double box[3], const double o[3], const double d[3], double t_min,
                           double *t0, double *t1)
{
    double lo = t_min, hi = INFINITY;
    for (int i = 0; i < 3; i++) {
        if (d[i] == 0) {
            if (o[i] < 0 || o[i] > box[i])
                return 0;
            continue;
        }
        double a = -o[i] / d[i], b = (box[i] - o[i]) / d[i];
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
    *t0 = lo;
    *t1 = hi;
    return 1;
}

/* ---- the brightness equation in double ------------------------------------------------ */

/* Piecewise linear, constant beyond the ends; points sorted with distinct values. */
static inline void num_tf_eval(const vl_scene_transfer *tf, double v, double rgba[4])
{
    const vl_tf_point *p = tf->points;
    int n = tf->n_points, i = 0;
    double w = 0;
    if (n == 0) {
        rgba[0] = rgba[1] = rgba[2] = rgba[3] = 0;
        return;
    }
    if (v <= p[0].value) {
        i = 0;
    } else if (v >= p[n - 1].value) {
        i = n - 1;
    } else {
        while (p[i + 1].value <= v)
            i++;
        w = (v - p[i].value) / (p[i + 1].value - p[i].value);
    }
    const vl_tf_point *a = &p[i], *b = i + 1 < n ? &p[i + 1] : &p[i];
    rgba[0] = a->r + w * (b->r - a->r);
    rgba[1] = a->g + w * (b->g - a->g);
    rgba[2] = a->b + w * (b->b - a->b);
    rgba[3] = a->opacity + w * (b->opacity - a->opacity);
    for (int c = 0; c < 4; c++)
        rgba[c] = rgba[c] < 0 ? 0 : rgba[c] > 1 ? 1 : rgba[c];
}

/* The smallest and largest of each channel of the transfer function over [lo, hi]:
 * at the ends or at a point inside, since it is linear in between. */
static inline void num_tf_range(const vl_scene_transfer *tf, double lo, double hi, double mn[4],
                                double mx[4])
{
    double e[4];
    num_tf_eval(tf, lo, mn);
    num_tf_eval(tf, lo, mx);
    num_tf_eval(tf, hi, e);
    for (int c = 0; c < 4; c++) {
        mn[c] = fmin(mn[c], e[c]);
        mx[c] = fmax(mx[c], e[c]);
    }
    for (int i = 0; i < tf->n_points; i++)
        if (tf->points[i].value > lo && tf->points[i].value < hi) {
            num_tf_eval(tf, tf->points[i].value, e);
            for (int c = 0; c < 4; c++) {
                mn[c] = fmin(mn[c], e[c]);
                mx[c] = fmax(mx[c], e[c]);
            }
        }
}

/* Opacity of a segment of physical length len for an opacity a per unit length. */
static inline double num_seg_alpha(double a, double len, double unit_phys)
{
    if (len <= 0)
        return 0;
    if (a >= 1)
        return 1;
    return -expm1(len / unit_phys * log1p(-a));
}

/* The data as the test knows them, in data units, and how to sample them. */
typedef struct {
    uint32_t dims[3];
    double spacing[3];
    const double *value; /* x fastest */
    const vl_scene_transfer *tf;
    vl_interpolation interp;
    double unit_phys; /* unit_vox times the smallest spacing */
} num_field;

static inline double num_voxel(const num_field *f, int64_t i, int64_t j, int64_t k)
{
    int64_t n[3] = {i, j, k};
    for (int a = 0; a < 3; a++)
        n[a] = n[a] < 0 ? 0 : n[a] >= (int64_t)f->dims[a] ? (int64_t)f->dims[a] - 1 : n[a];
    return f->value[n[0] + (int64_t)f->dims[0] * (n[1] + (int64_t)f->dims[1] * n[2])];
}

/* Cell-centred sampling with clamping to the edge voxels (DESIGN.md conventions). */
static inline double num_sample(const num_field *f, const double p[3])
{
    double u[3];
    int64_t i[3];
    for (int a = 0; a < 3; a++) {
        u[a] = p[a] / f->spacing[a];
        if (f->interp == VL_NEAREST) {
            i[a] = (int64_t)floor(u[a]);
        } else {
            u[a] -= 0.5;
            i[a] = (int64_t)floor(u[a]);
            u[a] -= (double)i[a];
        }
    }
    if (f->interp == VL_NEAREST)
        return num_voxel(f, i[0], i[1], i[2]);
    double acc = 0;
    for (int c = 0; c < 8; c++) {
        double w = 1;
        for (int a = 0; a < 3; a++)
            w *= (c >> a & 1) ? u[a] : 1 - u[a];
        if (w != 0)
            acc += w * num_voxel(f, i[0] + (c & 1), i[1] + (c >> 1 & 1), i[2] + (c >> 2 & 1));
    }
    return acc;
}

/*
 * Front-to-back compositing state. bound accumulates a first-order bound on how far the
 * renderer may be from this sum when each sample's value is off by up to dv data units
 * (its interpolation weights and the transfer table's spacing): the colour is
 * multilinear in each segment's (alpha, colour), with |dC/dalpha_i| <= T_i and
 * |dC/dc_i| = alpha_i T_i, and T_i is at most the product of (1 - smallest alpha) before.
 */
typedef struct {
    double c[3], t;
    double t_max, bound;
    long segments;
} num_ray;

static inline void num_ray_init(num_ray *r)
{
    r->c[0] = r->c[1] = r->c[2] = 0;
    r->t = r->t_max = 1;
    r->bound = 0;
    r->segments = 0;
}

static inline void num_ray_segment(num_ray *r, const num_field *f, double v, double len, double dv)
{
    double rgba[4];
    num_tf_eval(f->tf, v, rgba);
    double a = num_seg_alpha(rgba[3], len, f->unit_phys);
    for (int c = 0; c < 3; c++)
        r->c[c] += r->t * rgba[c] * a;
    r->t *= 1 - a;
    r->segments++;
    if (dv > 0) {
        double mn[4], mx[4];
        num_tf_range(f->tf, v - dv, v + dv, mn, mx);
        double a_lo = num_seg_alpha(mn[3], len, f->unit_phys);
        double a_hi = num_seg_alpha(mx[3], len, f->unit_phys);
        double dc = 0;
        for (int c = 0; c < 3; c++)
            if (mx[c] - mn[c] > dc)
                dc = mx[c] - mn[c];
        r->bound += r->t_max * ((a_hi - a_lo) + a_hi * dc);
        r->t_max *= 1 - a_lo;
    }
}

static inline void num_ray_finish(num_ray *r, const double bg[3], double out[3])
{
    for (int c = 0; c < 3; c++)
        out[c] = r->c[c] + r->t * bg[c];
}

static inline void num_point(const double o[3], const double d[3], double t, double p[3])
{
    for (int a = 0; a < 3; a++)
        p[a] = o[a] + t * d[a];
}

static inline int num_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/*
 * Exact for nearest interpolation: the field is constant in each voxel, so cut the ray
 * at every voxel boundary it crosses and composite each piece with its true length.
 */
static inline void num_integrate_cells(const num_field *f, const double o[3], const double d[3],
                                       double t0, double t1, const double bg[3], num_ray *r,
                                       double out[3])
{
    static double cuts[3 * 16384 + 2];
    size_t n = 0;
    cuts[n++] = t0;
    for (int a = 0; a < 3; a++) {
        if (d[a] == 0)
            continue;
        for (uint32_t k = 0; k <= f->dims[a]; k++) {
            double t = (k * f->spacing[a] - o[a]) / d[a];
            if (t > t0 && t < t1)
                cuts[n++] = t;
        }
    }
    cuts[n++] = t1;
    qsort(cuts, n, sizeof cuts[0], num_cmp_double);
    num_ray_init(r);
    for (size_t i = 0; i + 1 < n; i++) {
        double len = cuts[i + 1] - cuts[i], p[3];
        if (len <= 0)
            continue;
        num_point(o, d, 0.5 * (cuts[i] + cuts[i + 1]), p);
        num_ray_segment(r, f, num_sample(f, p), len, 0);
    }
    num_ray_finish(r, bg, out);
}

/*
 * The renderer's documented segmentation (src/raycast.h): samples at t = k h from the
 * camera's reference, each interior sample owning [(k - 1/2) h, (k + 1/2) h] inside the
 * ray's piece of the box, and the pieces before and after sampled at their own midpoints
 * with their true lengths. Same samples, so only fixed-point rounding separates it from
 * the renderer.
 */
static inline void num_integrate_steps(const num_field *f, const double o[3], const double d[3],
                                       double t0, double t1, double h, const double bg[3],
                                       double dv, num_ray *r, double out[3])
{
    double ka = ceil(t0 / h + 0.5), kb = floor(t1 / h - 0.5), p[3];
    double front_end, back_start;
    num_ray_init(r);
    if (kb >= ka) {
        front_end = (ka - 0.5) * h;
        back_start = (kb + 0.5) * h;
    } else if (kb == ka - 1) {
        front_end = back_start = (ka - 0.5) * h;
    } else {
        front_end = back_start = t1;
    }
    if (front_end > t1)
        front_end = t1;
    if (back_start < t0)
        back_start = t0;
    if (front_end > t0) {
        num_point(o, d, 0.5 * (t0 + front_end), p);
        num_ray_segment(r, f, num_sample(f, p), front_end - t0, dv);
    }
    for (double k = ka; k <= kb; k++) {
        num_point(o, d, k * h, p);
        num_ray_segment(r, f, num_sample(f, p), h, dv);
    }
    if (t1 > back_start) {
        num_point(o, d, 0.5 * (back_start + t1), p);
        num_ray_segment(r, f, num_sample(f, p), t1 - back_start, dv);
    }
    num_ray_finish(r, bg, out);
}

/* Midpoint rule with n equal pieces from t0 to t1: the fine reference for trilinear data. */
static inline void num_integrate_fine(const num_field *f, const double o[3], const double d[3],
                                      double t0, double t1, long n, const double bg[3],
                                      double out[3])
{
    num_ray r;
    double h = (t1 - t0) / (double)n, p[3];
    num_ray_init(&r);
    for (long i = 0; i < n; i++) {
        num_point(o, d, t0 + (i + 0.5) * h, p);
        num_ray_segment(&r, f, num_sample(f, p), h, 0);
    }
    num_ray_finish(&r, bg, out);
}

/* ---- a scene against the double sum over its own samples ---------------------------- */

typedef struct {
    const vl_volume *vol;
    num_field field;
    double bg[3];
    double rho_max;   /* largest extinction per voxel of the transfer function */
    double map_scale; /* data units per q16 unit */
    double max_diff;  /* largest neighbouring voxel difference, data units */
} setup;

static inline void setup_init(setup *u, const vl_volume *vol, const double *values,
                              const vl_scene_transfer *tf, double map_scale)
{
    const uint32_t *dims = vl_volume_dims(vol);
    const double *sp = vl_volume_spacing(vol);
    memset(u, 0, sizeof *u);
    u->vol = vol;
    memcpy(u->field.dims, dims, sizeof u->field.dims);
    memcpy(u->field.spacing, sp, sizeof u->field.spacing);
    u->field.value = values;
    u->field.tf = tf;
    u->map_scale = map_scale;
    for (int i = 0; i < tf->n_points; i++) {
        double a = tf->points[i].opacity, rho = a >= 1 ? 1e300 : -log1p(-a) / tf->unit_vox;
        if (rho > u->rho_max)
            u->rho_max = rho;
    }
    size_t n = (size_t)dims[0] * dims[1] * dims[2];
    for (size_t i = 0; i < n; i++) {
        size_t stride[3] = {1, dims[0], (size_t)dims[0] * dims[1]};
        size_t at[3] = {i % dims[0], i / dims[0] % dims[1], i / stride[2]};
        for (int a = 0; a < 3; a++)
            if (at[a] + 1 < dims[a]) {
                double d = fabs(values[i + stride[a]] - values[i]);
                if (d > u->max_diff)
                    u->max_diff = d;
            }
    }
}

/*
 * Renders s and compares every pixel with the double sum over the renderer's own samples
 * (num_integrate_steps). Tolerance: the rounding budget of the ray's segments, the
 * first-order bound of the sample values' error (num_dv for trilinear; the transfer
 * table's spacing unless exact_values says every sample lands on a table entry), and the
 * partial segments' lengths quantised to 2^-16 voxel (rho * 2^-16). With nearest, a ray
 * exactly on a voxel boundary may take either side: any of the four nudged rays counts.
 */
static inline void compare(num_case *c, int p, setup *u, const vl_scene *s, int exact_values,
                           const char *what)
{
    static float img[NUM_MAX_SIDE * NUM_MAX_SIDE * 3];
    const vl_scene_render *rs = &s->render;
    CHECK(num_render(u->vol, s, img) == 0);
    num_check_range(c, p, img, (size_t)rs->width * rs->height * 3);
    vl_camera cam;
    const uint32_t *dims = vl_volume_dims(u->vol);
    const double *sp = vl_volume_spacing(u->vol);
    CHECK(vl_camera_setup(&cam, &s->camera, dims, sp, rs->width, rs->height) == 0);
    u->field.interp = rs->interpolation;
    u->field.unit_phys = s->transfer.unit_vox * cam.vox_len;
    double dv = rs->interpolation == VL_TRILINEAR ? num_dv(p, u->max_diff, u->map_scale)
                : exact_values                    ? 0
                                                  : num_table_half(p) * u->map_scale;
    for (uint32_t py = 0; py < rs->height; py++)
        for (uint32_t px = 0; px < rs->width; px++) {
            const float *got = img + (py * rs->width + px) * 3;
            double o[3], d[3], t0, t1, want[3], best[3] = {0, 0, 0}, best_err = INFINITY, tol = 0;
            vl_camera_ray(&cam, px, py, o, d);
            int variants = rs->interpolation == VL_NEAREST ? 5 : 1;
            for (int k = 0; k < variants; k++) {
                double oo[3] = {o[0], o[1], o[2]};
                for (int a = 0, lateral = 0; a < 3 && k > 0; a++)
                    if (fabs(d[a]) < 0.5)
                        oo[a] += ((k - 1) >> lateral++ & 1 ? 1e-9 : -1e-9) * sp[a];
                num_ray r;
                if (num_clip(cam.box, oo, d, cam.t_min, &t0, &t1)) {
                    num_integrate_steps(&u->field, oo, d, t0, t1, rs->step_vox * cam.vox_len,
                                        s->render.background, dv, &r, want);
                } else {
                    num_ray_init(&r);
                    memcpy(want, s->render.background, sizeof want);
                }
                double err = 0;
                for (int ch = 0; ch < 3; ch++)
                    err = fmax(err, fabs(got[ch] - want[ch]));
                if (err < best_err) {
                    best_err = err;
                    memcpy(best, want, sizeof best);
                    tol = num_tol_round(p, (double)r.segments) + r.bound + u->rho_max / 65536;
                }
            }
            for (int ch = 0; ch < 3; ch++)
                num_expect(c, p, got[ch], best[ch], tol,
                           "%s az %g el %g step %g interp %d pixel %u,%u", what,
                           s->camera.azimuth_deg, s->camera.elevation_deg, rs->step_vox,
                           rs->interpolation, px, py);
        }
}

/* ---- deterministic random numbers (splitmix64) ---------------------------------------- */

static inline uint64_t num_rand(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/* Uniform in [0, 1). */
static inline double num_rand01(uint64_t *state)
{
    return (double)(num_rand(state) >> 11) * (1.0 / 9007199254740992.0);
}

static inline uint32_t num_rand_below(uint64_t *state, uint32_t n)
{
    return (uint32_t)(num_rand(state) % n);
}

#endif
