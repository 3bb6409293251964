/* Numerical hard cases of opacity: 0 and 1, tiny opacities over thousands of steps, steps
 * from 1/64 to 16 voxels, saturating colour, and monotonicity in opacity. Every case at
 * every precision preset. */
#include "num_util.h"

#define SIDE 12

static float img[NUM_MAX_SIDE * NUM_MAX_SIDE * 3];

static vl_volume *u8_volume(const uint32_t dims[3], const double spacing[3], const uint8_t *data)
{
    return num_volume(dims, spacing, vl_value_map_for_type(VL_U8), data, VL_U8);
}

static uint8_t *random_u8(const uint32_t dims[3], uint64_t seed)
{
    size_t n = (size_t)dims[0] * dims[1] * dims[2];
    uint8_t *d = malloc(n);
    for (size_t i = 0; i < n; i++)
        d[i] = (uint8_t)(num_rand(&seed) >> 56);
    return d;
}

/* Path length, in physical units, of pixel (px, py)'s ray through the box; 0 if it misses. */
static double pixel_path(const vl_camera *cam, uint32_t px, uint32_t py, double t_min)
{
    double o[3], d[3], t0, t1;
    vl_camera_ray(cam, px, py, o, d);
    return num_clip(cam->box, o, d, t_min, &t0, &t1) ? t1 - t0 : 0;
}

/*
 * Opacity 0 everywhere (with bright colours): every pixel is the background, whatever
 * the data, view, order, interpolation or step. Tolerance one LSB of the preset: the
 * background's own quantisation (half an LSB) and the final T * background product
 * (exact for T = 1).
 */
static void test_opacity_zero(void)
{
    num_case c;
    num_case_begin(&c, "opacity 0");
    const uint32_t dims[3] = {7, 7, 7};
    const double sp[3] = {1, 1, 1}, bg[3] = {0.3, 0.6, 0.9};
    uint8_t *data = random_u8(dims, 11);
    vl_volume *v = u8_volume(dims, sp, data);
    for (int p = 0; p < NUM_PRESETS; p++)
        for (int k = 0; k < 8; k++) {
            vl_scene s;
            num_scene(&s, SIDE, SIDE, p);
            s.render.order = k & 1 ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
            s.render.interpolation = k & 2 ? VL_NEAREST : VL_TRILINEAR;
            s.render.step_vox = k & 4 ? 1.0 / 64 : 0.7;
            s.camera.projection = k & 4 ? VL_PERSPECTIVE : VL_ORTHOGRAPHIC;
            s.camera.azimuth_deg = 30;
            s.camera.elevation_deg = 20;
            memcpy(s.render.background, bg, sizeof bg);
            s.transfer.n_points = 2;
            s.transfer.points[0] = (vl_tf_point){0, 1, 1, 1, 0};
            s.transfer.points[1] = (vl_tf_point){255, 1, 0.5, 0, 0};
            CHECK(num_render(v, &s, img) == 0);
            num_check_range(&c, p, img, SIDE * SIDE * 3);
            for (int i = 0; i < SIDE * SIDE * 3; i++)
                num_expect(&c, p, img[i], bg[i % 3], num_lsb(p), "k %d pixel %d", k, i / 3);
        }
    num_case_end(&c);
    vl_volume_destroy(v);
    free(data);
}

/*
 * Opacity 1 everywhere: the first sample decides the pixel. Layers along z, each its own
 * colour; axis views, so the first sample lies within half a step (at most half a voxel)
 * of the face the ray enters, where the value is that of the entry voxel (clamped for
 * trilinear). Tolerance two LSB: the premultiplied colour's quantisation and the T * ca
 * product; T is exactly 0 afterwards, so nothing else adds. Seen along x, a trilinear
 * ray between two layers samples a mixed value: add the colour slope (1/128 per data
 * unit) times num_dv.
 */
static void test_opacity_one(void)
{
    num_case c;
    num_case_begin(&c, "opacity 1");
    const uint32_t dims[3] = {5, 5, 9};
    const double sp[3] = {1, 1, 1}, bg[3] = {1, 1, 1};
    uint8_t data[5 * 5 * 9];
    double values[5 * 5 * 9];
    for (int i = 0; i < 5 * 5 * 9; i++)
        values[i] = data[i] = (uint8_t)(20 + 25 * (i / 25));
    vl_volume *v = u8_volume(dims, sp, data);
    vl_scene_transfer tf = {1, 3, {{0, 0, 1, 0.5, 1}, {128, 1, 0, 0.25, 1}, {255, 0.5, 0.5, 1, 1}}};
    const double az[] = {0, 180, 90, 270};
    const double steps[] = {1.0 / 64, 0.5, 1};
    for (int p = 0; p < NUM_PRESETS; p++)
        for (int k = 0; k < 4 * 3 * 4; k++) {
            vl_scene s;
            num_scene(&s, SIDE, SIDE, p);
            s.render.order = k & 1 ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
            s.render.interpolation = k & 2 ? VL_NEAREST : VL_TRILINEAR;
            s.render.step_vox = steps[(k >> 2) % 3];
            s.camera.azimuth_deg = az[k / 12];
            memcpy(s.render.background, bg, sizeof bg);
            s.transfer = tf;
            CHECK(num_render(v, &s, img) == 0);
            num_check_range(&c, p, img, SIDE * SIDE * 3);
            vl_camera cam;
            vl_camera_setup(&cam, &s.camera, dims, sp, SIDE, SIDE);
            num_field f = {{5, 5, 9}, {1, 1, 1}, values, &tf, s.render.interpolation, 1};
            for (uint32_t py = 0; py < SIDE; py++)
                for (uint32_t px = 0; px < SIDE; px++) {
                    double o[3], d[3], t0, t1, q[3], want[4] = {1, 1, 1, 0};
                    vl_camera_ray(&cam, px, py, o, d);
                    if (num_clip(cam.box, o, d, cam.t_min, &t0, &t1)) {
                        num_point(o, d, t0 + 1e-9, q);
                        num_tf_eval(&tf, num_sample(&f, q), want);
                    }
                    double tol = 2 * num_lsb(p);
                    if (k / 12 >= 2 && !(k & 2))
                        tol += num_dv(p, 25, 1.0 / 256) / 128;
                    for (int ch = 0; ch < 3; ch++)
                        num_expect(&c, p, img[(py * SIDE + px) * 3 + ch], want[ch], tol,
                                   "az %g step %g order %d interp %d pixel %u,%u", az[k / 12],
                                   s.render.step_vox, k & 1, (k >> 1) & 1, px, py);
                }
        }
    num_case_end(&c);
    vl_volume_destroy(v);
}

/*
 * 1e-5 per voxel through 1024 voxels: 1 - (1 - 1e-5)^1024 = 0.010187 must survive, at
 * steps 1, 1/8 and 1/64 (65536 segments). Seen as colour (colour 1, black background)
 * and as transmittance (colour 0, white background), both orders.
 * High: the rounding budget of num_tol_round (2 Q30 LSB per segment, 1.2e-4 at 65536
 * segments) -- the Q30 step opacity 1.6e-7 * 2^30 = 167 LSB keeps 0.3 % precision.
 * Fast and balanced cannot meet the case: a Q15 step opacity cannot hold 1e-5 * step
 * (0.33 LSB at step 1, 0.005 LSB at 1/64), and src/precision.h raises it to one LSB so
 * that it does not vanish. The bound they do meet: each step's opacity lies in
 * [a' / 2, 1.5 LSB] (the floor plus half an LSB of rounding), so the colour lies in
 * [exact / 2, 1 - (1 - 1.5 LSB)^n] and the transmittance in [(1 - 1.5 LSB)^n, 1 - (1 -
 * exact) / 2]; and, as everywhere, the sum of colour and transmittance-weighted
 * background stays in [0, 1].
 */
static void test_tiny_opacity(void)
{
    num_case c;
    num_case_begin(&c, "tiny opacity 1e-5 x 1024");
    const uint32_t dims[3] = {4, 4, 1024};
    const double sp[3] = {1, 1, 1};
    uint8_t *data = malloc(4 * 4 * 1024);
    memset(data, 100, 4 * 4 * 1024);
    vl_volume *v = u8_volume(dims, sp, data);
    const double steps[] = {1, 1.0 / 8, 1.0 / 64};
    double trans = pow(1 - 1e-5, 1024);
    for (int p = 0; p < NUM_PRESETS; p++)
        for (int k = 0; k < 12; k++) {
            int as_colour = k & 1;
            vl_scene s;
            num_scene(&s, 8, 8, p);
            s.render.order = k & 2 ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
            s.render.step_vox = steps[k / 4];
            s.render.interpolation = VL_NEAREST;
            s.camera.pixel_size_fit = 0;
            s.camera.pixel_size_vox = 0.5;
            double col = as_colour ? 1 : 0, bg = as_colour ? 0 : 1;
            s.render.background[0] = s.render.background[1] = s.render.background[2] = bg;
            s.transfer.n_points = 1;
            s.transfer.points[0] = (vl_tf_point){100, col, col, col, 1e-5};
            CHECK(num_render(v, &s, img) == 0);
            num_check_range(&c, p, img, 8 * 8 * 3);
            double want = as_colour ? 1 - trans : trans, n = 1024 / s.render.step_vox + 2;
            double lo = want, hi = want, tol = 0;
            if (p == 2) {
                tol = num_tol_round(p, n);
            } else {
                double floor_t = pow(1 - 1.5 * num_lsb(p), n);
                lo = as_colour ? 0.5 * want : floor_t;
                hi = as_colour ? 1 - floor_t : 1 - 0.5 * (1 - want);
            }
            for (int i = 0; i < 8 * 8 * 3; i++)
                num_expect(&c, p, img[i],
                           img[i] < lo   ? lo
                           : img[i] > hi ? hi
                                         : img[i],
                           tol, "step %g order %d %s pixel %d (exact %.6g, bounds [%.6g, %.6g])",
                           s.render.step_vox, (k >> 1) & 1, as_colour ? "colour" : "transmittance",
                           i / 3, want, lo, hi);
            if (!(k & 2))
                printf("tiny opacity %-8s step %-9g %-13s got %.6g exact %.6g\n",
                       num_preset_name(p), s.render.step_vox,
                       as_colour ? "colour" : "transmittance", img[0], want);
        }
    num_case_end(&c);
    vl_volume_destroy(v);
    free(data);
}

/*
 * Homogeneous slab 6 x 6 x 40 seen along z, x and y, at steps 1/64 ... 16 voxels:
 * exactly c (1 - (1 - a)^(L / unit)) + bg (1 - a)^(L / unit) per pixel, L the pixel's
 * path from its ray (the last partial step must get its true length). Also with
 * anisotropic spacing (2, 2, 0.5): the voxel unit is the smallest spacing. Tolerance: the
 * rounding budget for L / step + 2 segments, plus the two partial lengths' quantisation
 * to 2^-16 voxel (rho * 2^-16 in all).
 */
static void test_steps(void)
{
    num_case c;
    num_case_begin(&c, "homogeneous slab, steps");
    const uint32_t dims[3] = {6, 6, 40};
    uint8_t *data = malloc(6 * 6 * 40);
    memset(data, 100, 6 * 6 * 40);
    const double spacings[2][3] = {{1, 1, 1}, {2, 2, 0.5}};
    const double steps[] = {1.0 / 64, 1.0 / 8, 0.3, 0.5, 1, 2, 3.7, 8, 16};
    const double alphas[] = {0.01, 0.3, 0.9, 0.999};
    const double units[] = {1, 2.5};
    const double col[3] = {0.9, 0.5, 0.2}, bg[3] = {0.1, 0.2, 0.3};
    long run = 0;
    for (int sp = 0; sp < 2; sp++) {
        vl_volume *v = u8_volume(dims, spacings[sp], data);
        double vox = spacings[sp][0] < spacings[sp][2] ? spacings[sp][0] : spacings[sp][2];
        for (int view = 0; view < 3; view++)
            for (size_t st = 0; st < 9; st++)
                for (size_t a = 0; a < 4; a++)
                    for (size_t u = 0; u < 2; u++, run++)
                        for (int p = 0; p < NUM_PRESETS; p++) {
                            vl_scene s;
                            num_scene(&s, SIDE, SIDE, p);
                            s.render.step_vox = steps[st];
                            s.render.order = run & 1 ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
                            s.render.interpolation = run & 2 ? VL_NEAREST : VL_TRILINEAR;
                            s.camera.azimuth_deg = view == 1 ? 90 : 0;
                            s.camera.elevation_deg = view == 2 ? 90 : 0;
                            memcpy(s.render.background, bg, sizeof bg);
                            s.transfer.unit_vox = units[u];
                            s.transfer.n_points = 1;
                            s.transfer.points[0] = (vl_tf_point){100, col[0], col[1], col[2],
                                                                 alphas[a]};
                            CHECK(num_render(v, &s, img) == 0);
                            num_check_range(&c, p, img, SIDE * SIDE * 3);
                            vl_camera cam;
                            vl_camera_setup(&cam, &s.camera, dims, spacings[sp], SIDE, SIDE);
                            double rho = -log1p(-alphas[a]) / units[u];
                            for (uint32_t py = 0; py < SIDE; py++)
                                for (uint32_t px = 0; px < SIDE; px++) {
                                    double L = pixel_path(&cam, px, py, cam.t_min) / vox;
                                    double T = L > 0 ? pow(1 - alphas[a], L / units[u]) : 1;
                                    double tol = num_tol_round(p, L / steps[st] + 2) + rho / 65536;
                                    for (int ch = 0; ch < 3; ch++)
                                        num_expect(&c, p, img[(py * SIDE + px) * 3 + ch],
                                                   col[ch] * (1 - T) + bg[ch] * T, tol,
                                                   "spacing %d view %d step %g alpha %g unit %g "
                                                   "pixel %u,%u",
                                                   sp, view, steps[st], alphas[a], units[u], px,
                                                   py);
                                }
                        }
        vl_volume_destroy(v);
    }
    num_case_end(&c);
    free(data);
}

/*
 * Colour 1 at opacities up to 1 in front of a white background: the exact answer is 1
 * at every pixel, for any data (c (1 - T) + T = 1). An accumulator that wrapped would
 * show as a dark pixel; one that overshot as a value above 1. Random data, oblique and
 * perspective views, steps 1/64, 1 and 16. Tolerance: the rounding budget of the
 * pixel's segments; the range check holds everything to [0, 1 + 1e-6]; the RGB888
 * output must be 255 wherever the tolerance keeps the value above 254.5 / 255.
 */
static void test_saturation(void)
{
    num_case c;
    num_case_begin(&c, "saturating colour");
    const uint32_t dims[3] = {9, 9, 9};
    const double sp[3] = {1, 1, 1};
    uint8_t *data = random_u8(dims, 5);
    vl_volume *v = u8_volume(dims, sp, data);
    static uint8_t rgb[SIDE * SIDE * 3];
    const double steps[] = {1.0 / 64, 1, 16};
    for (int p = 0; p < NUM_PRESETS; p++)
        for (int k = 0; k < 24; k++) {
            vl_scene s;
            num_scene(&s, SIDE, SIDE, p);
            s.render.order = k & 1 ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
            s.render.interpolation = k & 2 ? VL_NEAREST : VL_TRILINEAR;
            s.render.step_vox = steps[(k >> 2) % 3];
            int persp = k >= 12;
            s.camera.projection = persp ? VL_PERSPECTIVE : VL_ORTHOGRAPHIC;
            s.camera.azimuth_deg = persp ? 200 : 30;
            s.camera.elevation_deg = persp ? -30 : 20;
            s.render.background[0] = s.render.background[1] = s.render.background[2] = 1;
            s.transfer.n_points = 3;
            s.transfer.points[0] = (vl_tf_point){0, 1, 1, 1, 0.5};
            s.transfer.points[1] = (vl_tf_point){128, 1, 1, 1, 0.999999};
            s.transfer.points[2] = (vl_tf_point){255, 1, 1, 1, 1};
            vl_renderer *r = NULL;
            CHECK(vl_renderer_create(&r, v, SIDE, SIDE) == 0);
            CHECK(vl_renderer_prepare(r, &s) == 0);
            for (uint32_t t = 0; t < vl_renderer_tile_count(r); t++)
                vl_renderer_render_tile(r, t);
            vl_renderer_read_float(r, img);
            vl_renderer_read_pixels(r, VL_RGB888, rgb, SIDE * 3);
            vl_renderer_destroy(r);
            num_check_range(&c, p, img, SIDE * SIDE * 3);
            vl_camera cam;
            vl_camera_setup(&cam, &s.camera, dims, sp, SIDE, SIDE);
            for (uint32_t py = 0; py < SIDE; py++)
                for (uint32_t px = 0; px < SIDE; px++) {
                    double L = pixel_path(&cam, px, py, cam.t_min);
                    double tol = num_tol_round(p, L / s.render.step_vox + 2);
                    for (int ch = 0; ch < 3; ch++) {
                        size_t i = (py * SIDE + px) * 3 + ch;
                        num_expect(&c, p, img[i], 1, tol, "k %d pixel %u,%u", k, px, py);
                        if (tol < 0.5 / 255 && rgb[i] != 255)
                            num_fail(&c, p, "rgb888 %u at pixel %u,%u (k %d)", rgb[i], px, py, k);
                    }
                }
        }
    num_case_end(&c);
    vl_volume_destroy(v);
    free(data);
}

/*
 * More opacity never lets more background through: a black absorbing volume (colour 0)
 * before a white background shows the transmittance; scaling every transfer-function
 * opacity up must never raise a pixel. No tolerance without early termination: each
 * rounded product is monotone in its operands, so the fixed-point pipeline is monotone
 * exactly. With the default early termination (T <= 0.002 stops the ray) a more opaque
 * ray may stop with T up to 0.002 while a less opaque one goes on to a darker end: an
 * increase of at most the termination threshold is allowed there.
 */
static void test_monotone(void)
{
    num_case c;
    num_case_begin(&c, "monotone in opacity");
    const uint32_t dims[3] = {10, 10, 10};
    const double sp[3] = {1, 1, 1};
    uint8_t *data = random_u8(dims, 99);
    vl_volume *v = u8_volume(dims, sp, data);
    static float prev[SIDE * SIDE * 3];
    for (int p = 0; p < NUM_PRESETS; p++)
        for (int k = 0; k < 8; k++) {
            double termination = k & 4 ? 0.002 : 0;
            for (int level = 0; level <= 12; level++) {
                double scale = level / 10.0;
                vl_scene s;
                num_scene(&s, SIDE, SIDE, p);
                s.render.termination = termination;
                s.render.order = k & 1 ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
                s.render.step_vox = k & 2 ? 0.125 : 0.5;
                s.camera.azimuth_deg = 25;
                s.camera.elevation_deg = 15;
                s.render.background[0] = s.render.background[1] = s.render.background[2] = 1;
                s.transfer.n_points = 3;
                s.transfer.points[0] = (vl_tf_point){0, 0, 0, 0, 0};
                s.transfer.points[1] = (vl_tf_point){100, 0, 0, 0, fmin(1, 0.3 * scale)};
                s.transfer.points[2] = (vl_tf_point){255, 0, 0, 0, fmin(1, 0.8 * scale)};
                CHECK(num_render(v, &s, img) == 0);
                num_check_range(&c, p, img, SIDE * SIDE * 3);
                if (level == 0)
                    for (int i = 0; i < SIDE * SIDE * 3; i++)
                        num_expect(&c, p, img[i], 1, 0, "scale 0 pixel %d", i / 3);
                else
                    for (int i = 0; i < SIDE * SIDE * 3; i++) {
                        c.checks[p]++;
                        if (img[i] > prev[i] + termination)
                            num_fail(&c, p, "pixel %d rose from %.9g to %.9g at scale %g (k %d)",
                                     i / 3, (double)prev[i], (double)img[i], scale, k);
                    }
                memcpy(prev, img, sizeof prev);
            }
        }
    num_case_end(&c);
    vl_volume_destroy(v);
    free(data);
}

int main(void)
{
    test_opacity_zero();
    test_opacity_one();
    test_tiny_opacity();
    test_steps();
    test_saturation();
    test_monotone();
    TEST_DONE();
}
