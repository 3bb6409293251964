/* Property tests: random small volumes and random piecewise-linear transfer functions
 * (deterministic seed) against the double integrator on every pixel's ray. Every preset. */
#include "num_util.h"

#define SIDE 12

static float img[SIDE * SIDE * 3];

typedef struct {
    uint32_t dims[3];
    double sp[3];
    uint8_t *data;
    double *values;
    vl_scene_transfer tf;
    vl_scene scene_template;
} random_case;

/* A random transfer function: 2..6 points at distinct u8 values, colours in [0, 1],
 * opacities in [0, 0.95], some exactly 0. */
static void random_tf(uint64_t *seed, vl_scene_transfer *tf)
{
    int n = 2 + (int)num_rand_below(seed, 5);
    tf->n_points = n;
    tf->unit_vox = (const double[]){1, 2, 0.5}[num_rand_below(seed, 3)];
    double v = num_rand_below(seed, 40);
    for (int i = 0; i < n; i++) {
        vl_tf_point *p = &tf->points[i];
        p->value = v;
        v += 1 + num_rand_below(seed, 90);
        p->r = num_rand01(seed);
        p->g = num_rand01(seed);
        p->b = num_rand01(seed);
        p->opacity = num_rand_below(seed, 4) == 0 ? 0 : 0.95 * num_rand01(seed);
    }
}

/*
 * Nearest, axis views: the dimension along the view is odd and the spacing along it is
 * the voxel unit, so the steps 1, 1/3 and 1/5 put segment ends exactly on voxel
 * boundaries, and the renderer's sum is the exact integral up to fixed-point rounding:
 * the cell integrator (num_integrate_cells, true lengths through each voxel) must agree
 * within num_tol_round of the ray's segments plus the partial lengths' quantisation.
 * Voxel values are u8, exact transfer-table entries at every preset.
 */
static void test_nearest(void)
{
    num_case c;
    num_case_begin(&c, "random volumes, nearest");
    uint64_t seed = 20240611;
    const double views[6][2] = {{0, 0}, {180, 0}, {90, 0}, {270, 0}, {0, 90}, {0, -90}};
    const int axis_of_view[6] = {2, 2, 0, 0, 1, 1};
    for (int vol = 0; vol < 20; vol++) {
        int vi = (int)num_rand_below(&seed, 6), ax = axis_of_view[vi];
        uint32_t dims[3];
        double sp[3];
        for (int a = 0; a < 3; a++) {
            dims[a] = 1 + num_rand_below(&seed, 12);
            sp[a] = (const double[]){1, 1.5, 2}[num_rand_below(&seed, 3)];
        }
        dims[ax] |= 1;
        if (dims[ax] > 12)
            dims[ax] = 11;
        sp[ax] = 1;
        size_t n = (size_t)dims[0] * dims[1] * dims[2];
        uint8_t *data = malloc(n);
        double *values = malloc(n * sizeof *values);
        for (size_t i = 0; i < n; i++)
            values[i] = data[i] = (uint8_t)(num_rand(&seed) >> 56);
        vl_scene_transfer tf;
        random_tf(&seed, &tf);
        double step = (const double[]){1, 1.0 / 3, 0.2}[num_rand_below(&seed, 3)];
        double bg[3] = {num_rand01(&seed), num_rand01(&seed), num_rand01(&seed)};
        int order = (int)num_rand_below(&seed, 2);
        vl_volume *v = num_volume(dims, sp, vl_value_map_for_type(VL_U8), data, VL_U8);
        double rho_max = 0;
        for (int i = 0; i < tf.n_points; i++)
            rho_max = fmax(rho_max, -log1p(-tf.points[i].opacity) / tf.unit_vox);
        num_field f = {{dims[0], dims[1], dims[2]},
                       {sp[0], sp[1], sp[2]},
                       values,
                       &tf,
                       VL_NEAREST,
                       tf.unit_vox};
        for (int p = 0; p < NUM_PRESETS; p++) {
            vl_scene s;
            num_scene(&s, SIDE, SIDE, p);
            s.camera.azimuth_deg = views[vi][0];
            s.camera.elevation_deg = views[vi][1];
            s.render.step_vox = step;
            s.render.interpolation = VL_NEAREST;
            s.render.order = order ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
            memcpy(s.render.background, bg, sizeof bg);
            s.transfer = tf;
            CHECK(num_render(v, &s, img) == 0);
            num_check_range(&c, p, img, SIDE * SIDE * 3);
            vl_camera cam;
            vl_camera_setup(&cam, &s.camera, dims, sp, SIDE, SIDE);
            for (uint32_t py = 0; py < SIDE; py++)
                for (uint32_t px = 0; px < SIDE; px++) {
                    double o[3], d[3], t0, t1, want[3];
                    num_ray r;
                    vl_camera_ray(&cam, px, py, o, d);
                    double L = 0;
                    if (num_clip(cam.box, o, d, cam.t_min, &t0, &t1)) {
                        num_integrate_cells(&f, o, d, t0, t1, bg, &r, want);
                        L = t1 - t0;
                    } else {
                        memcpy(want, bg, sizeof want);
                    }
                    double tol = num_tol_round(p, L / step + 2) + rho_max / 65536;
                    for (int ch = 0; ch < 3; ch++)
                        num_expect(&c, p, img[(py * SIDE + px) * 3 + ch], want[ch], tol,
                                   "volume %d dims %ux%ux%u view %d step %g pixel %u,%u", vol,
                                   dims[0], dims[1], dims[2], vi, step, px, py);
                }
        }
        vl_volume_destroy(v);
        free(data);
        free(values);
    }
    num_case_end(&c);
}

/*
 * Trilinear, oblique and perspective views, step 1/8: against a fine double integration
 * (midpoint rule, 64 pieces per voxel of path). By the triangle inequality
 * |R - F| <= |R - D| + |D - F|, with D the double sum over the renderer's own samples:
 * |R - D| is bounded by the rounding budget plus the first-order value bound (num_dv:
 * weights, lerps, table spacing) that num_integrate_steps accumulates, and |D - F| -- the
 * discretisation error of the step -- is computed (the 1/255 cap of high applies to
 * |R - D| only). The fine reference's own error is
 * estimated by halving its piece (|F - F2|) and added.
 */
static void test_trilinear(void)
{
    num_case c, cf;
    num_case_begin(&c, "random trilinear, same samples");
    num_case_begin(&cf, "random trilinear vs fine");
    uint64_t seed = 77;
    double worst_disc = 0;
    for (int vol = 0; vol < 10; vol++) {
        uint32_t dims[3];
        const double sp[3] = {1, 1, 1};
        for (int a = 0; a < 3; a++)
            dims[a] = 2 + num_rand_below(&seed, 9);
        size_t n = (size_t)dims[0] * dims[1] * dims[2];
        uint8_t *data = malloc(n);
        double *values = malloc(n * sizeof *values);
        for (size_t i = 0; i < n; i++)
            values[i] = data[i] = (uint8_t)(num_rand(&seed) >> 56);
        vl_scene_transfer tf;
        random_tf(&seed, &tf);
        vl_volume *v = num_volume(dims, sp, vl_value_map_for_type(VL_U8), data, VL_U8);
        setup u;
        setup_init(&u, v, values, &tf, 1.0 / 256);
        u.field.interp = VL_TRILINEAR;
        u.field.unit_phys = tf.unit_vox;
        double az = 360 * num_rand01(&seed), el = 160 * num_rand01(&seed) - 80;
        int persp = vol & 1;
        for (int p = 0; p < NUM_PRESETS; p++) {
            vl_scene s;
            num_scene(&s, SIDE, SIDE, p);
            s.camera.projection = persp ? VL_PERSPECTIVE : VL_ORTHOGRAPHIC;
            s.camera.azimuth_deg = az;
            s.camera.elevation_deg = el;
            s.render.step_vox = 0.125;
            s.render.order = vol & 2 ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
            s.transfer = tf;
            CHECK(num_render(v, &s, img) == 0);
            num_check_range(&c, p, img, SIDE * SIDE * 3);
            vl_camera cam;
            vl_camera_setup(&cam, &s.camera, dims, sp, SIDE, SIDE);
            double dv = num_dv(p, u.max_diff, u.map_scale);
            for (uint32_t py = 0; py < SIDE; py++)
                for (uint32_t px = 0; px < SIDE; px++) {
                    double o[3], d[3], t0, t1, D[3] = {0, 0, 0}, F[3] = {0, 0, 0}, F2[3];
                    double bound = 0, segs = 0;
                    vl_camera_ray(&cam, px, py, o, d);
                    if (num_clip(cam.box, o, d, cam.t_min, &t0, &t1)) {
                        num_ray r;
                        long pieces = (long)ceil((t1 - t0) * 64);
                        num_integrate_steps(&u.field, o, d, t0, t1, 0.125, s.render.background, dv,
                                            &r, D);
                        num_integrate_fine(&u.field, o, d, t0, t1, pieces, s.render.background, F);
                        num_integrate_fine(&u.field, o, d, t0, t1, 2 * pieces, s.render.background,
                                           F2);
                        bound = r.bound;
                        segs = (double)r.segments;
                        for (int ch = 0; ch < 3; ch++) {
                            double e = fabs(F[ch] - F2[ch]) + fabs(D[ch] - F[ch]);
                            if (e > worst_disc)
                                worst_disc = e;
                        }
                    }
                    for (int ch = 0; ch < 3; ch++) {
                        double got = img[(py * SIDE + px) * 3 + ch];
                        double tol_same = num_tol_round(p, segs) + bound + u.rho_max / 65536;
                        num_expect(&c, p, got, D[ch], tol_same,
                                   "same samples, volume %d pixel %u,%u", vol, px, py);
                        /* the 1/255 promise of high covers the fixed-point part, not the step */
                        if (p == 2 && tol_same > NUM_ONE_255)
                            tol_same = NUM_ONE_255;
                        double tol_fine = tol_same + fabs(D[ch] - F[ch]) + fabs(F[ch] - F2[ch]);
                        num_expect_uncapped(&cf, p, got, F[ch], tol_fine,
                                            "fine reference, volume %d pixel %u,%u", vol, px, py);
                    }
                }
        }
        vl_volume_destroy(v);
        free(data);
        free(values);
    }
    printf("trilinear: largest step discretisation |D - F| + |F - F2| = %.3g\n", worst_disc);
    num_case_end(&c);
    num_case_end(&cf);
}

int main(void)
{
    test_nearest();
    test_trilinear();
    TEST_DONE();
}
