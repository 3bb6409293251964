/* Property: any scene the checks accept renders to finite pixels in both renderers, and
 * the fixed-point renderer accepts every scene the reference accepts. Random scenes are
 * drawn from the edges of every limit in src/vl_limits.h (and a little past them). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "reference.h"
#include "render.h"
#include "vl_error.h"
#include "vl_io.h"
#include "volume.h"

static int failures;
static uint64_t rng_state = 0x9e3779b97f4a7c15ull;

static uint64_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}

static double uniform(double lo, double hi)
{
    return lo + (hi - lo) * (double)(rnd() >> 11) / 9007199254740992.0;
}

/* 10^x for x uniform in lo..hi: spreads draws over every order of magnitude. */
static double log_uniform(double lo, double hi)
{
    return pow(10, uniform(lo, hi));
}

static int pick(int n)
{
    return (int)(rnd() % (uint64_t)n);
}

/* A positive value for a key limited to lo..hi: a quarter of the draws at each limit
 * itself (where a limit set too loosely shows), the rest spread over every order of
 * magnitude between them and a little beyond (where the refusals are tested). */
static double edge_log(double lo, double hi)
{
    switch (pick(4)) {
    case 0:
        return lo;
    case 1:
        return hi;
    default:
        return log_uniform(log10(lo) - 0.1, log10(hi) + 0.1);
    }
}

static double extreme_angle(void)
{
    switch (pick(4)) {
    case 0:
        return 90.0 * (pick(9) - 4); /* axis-aligned: rays along a grid plane */
    case 1:
        return uniform(-VL_ANGLE_MAX_DEG, VL_ANGLE_MAX_DEG);
    case 2:
        return pick(2) ? VL_ANGLE_MAX_DEG : -VL_ANGLE_MAX_DEG;
    default:
        return uniform(-360, 360);
    }
}

/* Samples spread over many orders of magnitude, so that the value map, the transfer
 * function and the slope all meet extreme ranges. */
static void fill_volume(vl_raw_volume *v, double magnitude)
{
    size_t n = (size_t)v->dims[0] * v->dims[1] * v->dims[2];
    v->data = malloc(n * vl_type_size(v->type));
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    int smooth = pick(2); /* a ramp along a random direction: graded values along rays */
    double dir[3] = {uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)};
    for (size_t i = 0; i < n; i++) {
        double x, u = uniform(-1, 1);
        if (smooth) {
            size_t nx = v->dims[0], ny = v->dims[1];
            double p[3] = {(double)(i % nx) / nx, (double)(i / nx % ny) / ny,
                           (double)(i / (nx * ny)) / v->dims[2]};
            u = (dir[0] * p[0] + dir[1] * p[1] + dir[2] * p[2]) / 3;
        }
        switch (v->type) {
        case VL_U8:
            x = floor(127.5 + 127.5 * u);
            ((uint8_t *)v->data)[i] = (uint8_t)x;
            break;
        case VL_U16:
            x = floor(32767.5 + 32767.5 * u);
            ((uint16_t *)v->data)[i] = (uint16_t)x;
            break;
        case VL_S16:
            x = floor(32767.5 * u);
            ((int16_t *)v->data)[i] = (int16_t)x;
            break;
        case VL_F32: {
            float f = (float)(u * magnitude);
            ((float *)v->data)[i] = f;
            x = f;
            break;
        }
        default:
            x = u * magnitude;
            ((double *)v->data)[i] = x;
            break;
        }
        lo = x < lo ? x : lo;
        hi = x > hi ? x : hi;
    }
    v->data_min = lo;
    v->data_max = hi;
}

static void random_volume(vl_raw_volume *v)
{
    static const vl_sample_type types[] = {VL_U8, VL_U16, VL_S16, VL_F32, VL_F64};
    memset(v, 0, sizeof *v);
    for (int a = 0; a < 3; a++)
        v->dims[a] = 1 + (uint32_t)pick(pick(2) ? 4 : 24);
    v->type = types[pick(5)];
    /* one scale for the volume, each axis up to 10^3.3 apart: some ratios past the limit */
    double base = edge_log(VL_SPACING_MIN, VL_SPACING_MAX);
    for (int a = 0; a < 3; a++)
        v->spacing[a] = base * (pick(3) ? 1 : log_uniform(0, 3.3));
    double magnitude = v->type == VL_F32 ? edge_log(1e-30, 3e38) : edge_log(1e-30, 1e40);
    fill_volume(v, magnitude);
}

static void random_transfer(vl_scene *s, const vl_raw_volume *v)
{
    vl_scene_transfer *t = &s->transfer;
    t->unit_vox = edge_log(VL_UNIT_VOX_MIN, VL_UNIT_VOX_MAX);
    double lo = s->volume.slope * v->data_min + s->volume.intercept;
    double hi = s->volume.slope * v->data_max + s->volume.intercept;
    t->n_points = pick(7);
    int inside = pick(2); /* ramps within the data, as real scenes have them */
    double value = inside ? lo : pick(2) ? lo - fabs(lo) * uniform(0, 1) : -log_uniform(-5, 38.1);
    for (int i = 0; i < t->n_points; i++) {
        vl_tf_point *p = &t->points[i];
        /* equal values (a step), values inside the data range, or far outside it */
        if (inside)
            value = i == 0 ? lo + uniform(0, 0.5) * (hi - lo)
                           : value + uniform(0, 1) * (hi - value);
        else if (i > 0 && pick(4))
            value += pick(3) ? uniform(0, 1) * (hi - lo) : log_uniform(-3, 38);
        if (!isfinite(value) || value > VL_DATA_ABS_MAX)
            value = VL_DATA_ABS_MAX;
        p->value = value;
        p->r = uniform(0, 1);
        p->g = pick(2) ? p->r : uniform(0, 1);
        p->b = uniform(0, 1);
        static const double opacities[] = {0, 1, 1e-5, 0.999999};
        p->opacity = pick(2) ? opacities[pick(4)] : uniform(0, 1);
    }
}

static void random_camera(vl_scene *s, const vl_raw_volume *v)
{
    vl_scene_camera *c = &s->camera;
    c->projection = pick(2) ? VL_PERSPECTIVE : VL_ORTHOGRAPHIC;
    c->azimuth_deg = extreme_angle();
    c->elevation_deg = extreme_angle();
    c->roll_deg = pick(2) ? 0 : extreme_angle();
    c->fov_deg = pick(4) ? edge_log(VL_FOV_MIN_DEG, 179.999) : 179.999;
    if (c->fov_deg >= 180)
        c->fov_deg = 179.999;
    c->distance_fit = pick(2);
    double diag = 0;
    for (int a = 0; a < 3; a++)
        diag += (v->dims[a] * v->spacing[a]) * (v->dims[a] * v->spacing[a]);
    c->distance = c->distance_fit ? 0
                  : pick(5)       ? sqrt(diag) * edge_log(1e-3, VL_DISTANCE_MAX_DIAMETERS)
                                  : 0;
    c->pixel_size_fit = pick(2);
    c->pixel_size_vox = c->pixel_size_fit ? 0 : edge_log(VL_PIXEL_VOX_MIN, VL_PIXEL_VOX_MAX);
}

static void random_render(vl_scene *s, double spacing_ratio)
{
    vl_scene_render *r = &s->render;
    r->width = 1 + (uint32_t)pick(16);
    r->height = 1 + (uint32_t)pick(16);
    /* the finest steps only where the ray is short in voxels, to keep the run short */
    r->step_vox = spacing_ratio > 4 ? log_uniform(-0.6, 3) : log_uniform(-3, 3);
    r->interpolation = pick(2) ? VL_NEAREST : VL_TRILINEAR;
    r->order = pick(4) ? VL_FRONT_TO_BACK : VL_BACK_TO_FRONT;
    static const double terms[] = {0, 0.002, 0.5, 0.999};
    r->termination = terms[pick(4)];
    r->tile = 1 + (uint32_t)pick(8);
    r->algorithm = pick(3) ? VL_RAYCAST : VL_SHELLS;
    r->precision = (vl_precision)pick(3);
    r->jitter = pick(2);
    r->preintegrated = pick(4) == 0;
    r->skip_empty = pick(2);
    r->simd = pick(3);
    for (int k = 0; k < 3; k++)
        r->background[k] = pick(2) ? 0 : uniform(0, 1);
}

/* Brightness is a weighted mean of colours and the background, all in 0..1. The fixed-point
 * compositor rounds up (NUMERICS.md: any contribution adds at least one LSB), so it may pass
 * 1 by a few LSBs of its 15-bit fraction at most: 1e-3 is over 30 of them. */
#define PIXEL_MAX (1.0 + 1e-3)

/* The failing case, so that it can be replayed with `voxlum` on a file of these dims. */
static void dump(const vl_scene *s, const vl_raw_volume *raw)
{
    static char text[65536];
    if (vl_scene_format(s, text, sizeof text) > 0)
        fprintf(stderr, "  volume %u x %u x %u %s, spacing %g %g %g, values %g..%g\n%s",
                raw->dims[0], raw->dims[1], raw->dims[2], vl_type_name(raw->type), raw->spacing[0],
                raw->spacing[1], raw->spacing[2], raw->data_min, raw->data_max, text);
}

static int check_pixels(const char *who, int trial, const float *px, size_t n, const vl_scene *s,
                        const vl_raw_volume *raw)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(px[i]) || px[i] < 0 || px[i] > PIXEL_MAX) {
            fprintf(stderr, "trial %d: %s pixel value %zu is %g\n", trial, who, i / 3,
                    (double)px[i]);
            dump(s, raw);
            failures++;
            return -1;
        }
    return 0;
}

static int render_core(const vl_scene *s, const vl_raw_volume *raw, float *px, int trial)
{
    vl_volume *vol = NULL;
    vl_renderer *r = NULL;
    vl_value_map map = vl_value_map_for_range(raw->type, raw->data_min, raw->data_max);
    int rc = vl_volume_create(&vol, raw->dims, raw->spacing, map);
    if (rc == VL_OK)
        rc = vl_volume_put_all(vol, raw->data, raw->type);
    if (rc == VL_OK)
        rc = vl_renderer_create(&r, vol, s->render.width, s->render.height);
    if (rc == VL_OK)
        rc = vl_renderer_prepare(r, s);
    if (rc == VL_OK) {
        for (uint32_t t = 0; t < vl_renderer_tile_count(r); t++)
            vl_renderer_render_tile(r, t);
        vl_renderer_read_float(r, px);
    } else {
        fprintf(stderr, "trial %d: the checks accept the scene but the core refuses it: %s\n",
                trial, vl_strerror(rc));
        failures++;
    }
    vl_renderer_destroy(r);
    vl_volume_destroy(vol);
    return rc;
}

static void run_scene(const vl_scene *sp, const vl_raw_volume *rawp, int trial, int *accepted,
                      int *refused);

/* Each limit on its own, at the limit, on a scene where it matters: a ramp through the
 * volume crossing a transfer function that is transparent below a value and opaque-ish
 * above, seen along and across the grid, so that the reference meets the jump in
 * extinction inside a piece and the fixed-point tables meet their extreme entries. */
static void edge_cases(int *accepted, int *refused)
{
    static uint16_t ramp[12 * 12 * 12];
    vl_raw_volume raw = {.dims = {12, 12, 12}, .spacing = {1, 1, 1}, .type = VL_U16, .data = ramp};
    for (uint32_t i = 0; i < 12 * 12 * 12; i++)
        ramp[i] = (uint16_t)(1000 * (i % 12) + 700 * (i / 12 % 12) + 300 * (i / 144));
    raw.data_max = 1000 * 11 + 700 * 11 + 300 * 11;
    for (int c = 0; c < 14 * 4; c++) {
        vl_scene s;
        vl_scene_defaults(&s);
        s.render.width = s.render.height = 8;
        s.transfer.n_points = 3;
        s.transfer.points[0] = (vl_tf_point){4000, 1, 1, 1, 0};
        s.transfer.points[1] = (vl_tf_point){9000, 1, 0.5, 0.2, 0.3};
        s.transfer.points[2] = (vl_tf_point){16000, 0.2, 0.5, 1, 1};
        double sp = 1;
        switch (c % 14) {
        case 0:
            s.transfer.unit_vox = VL_UNIT_VOX_MIN;
            break;
        case 1:
            s.transfer.unit_vox = VL_UNIT_VOX_MAX;
            break;
        case 2:
            s.volume.slope = VL_SLOPE_MAX;
            s.volume.intercept = -0.5 * VL_DATA_ABS_MAX;
            break;
        case 3:
            s.volume.slope = VL_SLOPE_MIN;
            break;
        case 4:
            sp = VL_SPACING_MIN;
            break;
        case 5:
            sp = VL_SPACING_MAX;
            break;
        case 6:
            raw.spacing[2] = VL_SPACING_RATIO_MAX;
            s.render.step_vox = 4;
            break;
        case 7:
            s.camera.projection = VL_PERSPECTIVE;
            s.camera.fov_deg = VL_FOV_MIN_DEG;
            break;
        case 8:
            s.camera.projection = VL_PERSPECTIVE;
            s.camera.distance_fit = 0;
            s.camera.distance = 0.99 * VL_DISTANCE_MAX_DIAMETERS * 12 * sqrt(3);
            break;
        case 9:
            s.camera.pixel_size_fit = 0;
            s.camera.pixel_size_vox = VL_PIXEL_VOX_MIN;
            break;
        case 10:
            s.camera.pixel_size_fit = 0;
            s.camera.pixel_size_vox = VL_PIXEL_VOX_MAX;
            break;
        case 11:
            s.transfer.points[0].value = -VL_DATA_ABS_MAX;
            s.transfer.points[2].value = VL_DATA_ABS_MAX;
            break;
        case 12:
            s.render.step_vox = 1.0 / 1024;
            break;
        default:
            s.camera.azimuth_deg = VL_ANGLE_MAX_DEG;
            s.camera.elevation_deg = -VL_ANGLE_MAX_DEG;
            s.camera.roll_deg = VL_ANGLE_MAX_DEG;
            break;
        }
        if (c % 14 != 6)
            raw.spacing[0] = raw.spacing[1] = raw.spacing[2] = sp;
        /* four views: along z, oblique, grazing along a face, and from the far side */
        static const double az[4] = {0, 33.3, 90, 180}, el[4] = {0, 21.7, 0.001, -37.3};
        if (c % 14 != 13) {
            s.camera.azimuth_deg = az[c / 14];
            s.camera.elevation_deg = el[c / 14];
        }
        s.render.interpolation = VL_TRILINEAR;
        run_scene(&s, &raw, -1 - c, accepted, refused);
        raw.spacing[0] = raw.spacing[1] = raw.spacing[2] = 1;
    }
}

static void run_scene(const vl_scene *sp, const vl_raw_volume *rawp, int trial, int *accepted,
                      int *refused)
{
    float core[16 * 16 * 3], ref[16 * 16 * 3];
    vl_scene s = *sp;
    vl_raw_volume raw = *rawp;
    vl_err err = {{0}};
    vl_reference_opts o;
    vl_reference_opts_defaults(&o);
    o.threads = 1;
    vl_reference *rr = NULL;
    int checked = vl_scene_check_volume(&s, &raw, "t", &err);
    int ref_rc = vl_reference_create(&rr, &s, &raw, &o);
    vl_reference_destroy(rr);
    if ((checked == VL_OK) != (ref_rc == VL_OK)) {
        fprintf(stderr, "trial %d: the checks say %d, the reference %d (%s)\n", trial, checked,
                ref_rc, err.msg);
        failures++;
    }
    if (checked != VL_OK) {
        (*refused)++;
        if (!err.msg[0] || strchr(err.msg, '\n')) {
            fprintf(stderr, "trial %d: refusal without one clear line: '%s'\n", trial, err.msg);
            failures++;
        }
        return;
    }
    (*accepted)++;
    size_t n = (size_t)s.render.width * s.render.height * 3;
    if (render_core(&s, &raw, core, trial) == VL_OK)
        check_pixels("fixed-point", trial, core, n, &s, &raw);
    if (vl_reference_render(&s, &raw, &o, ref) != VL_OK) {
        fprintf(stderr, "trial %d: the reference accepted the scene, then refused it\n", trial);
        failures++;
    } else {
        check_pixels("reference", trial, ref, n, &s, &raw);
    }
}

int main(int argc, char **argv)
{
    int trials = argc > 1 ? atoi(argv[1]) : 400;
    int accepted = 0, refused = 0;
    for (int trial = 0; trial < trials; trial++) {
        vl_raw_volume raw;
        vl_scene s;
        random_volume(&raw);
        vl_scene_defaults(&s);
        s.volume.slope = pick(3) ? 1 : edge_log(VL_SLOPE_MIN, VL_SLOPE_MAX);
        s.volume.intercept = pick(3) ? 0 : (pick(2) ? -1 : 1) * edge_log(1e-5, VL_DATA_ABS_MAX);
        random_transfer(&s, &raw);
        random_camera(&s, &raw);
        double smin = fmin(raw.spacing[0], fmin(raw.spacing[1], raw.spacing[2]));
        double smax = fmax(raw.spacing[0], fmax(raw.spacing[1], raw.spacing[2]));
        random_render(&s, smax / smin);

        run_scene(&s, &raw, trial, &accepted, &refused);
        free(raw.data);
    }
    edge_cases(&accepted, &refused);
    printf("%d scenes: %d accepted, %d refused, %d failure(s)\n", trials, accepted, refused,
           failures);
    /* a generator that only produced refusals (or only acceptances) would test nothing */
    if (accepted < trials / 4 || refused < trials / 20) {
        fprintf(stderr, "the generator is off: too few accepted or refused scenes\n");
        failures++;
    }
    return failures ? 1 : 0;
}
