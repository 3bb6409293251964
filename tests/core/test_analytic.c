/* Analytic checks of the brightness equation through the fixed-point renderer. */
#include <stdlib.h>
#include <string.h>
#include "vl_test.h"
#include "render.h"
#include "scene.h"
#include "volume.h"

#define W 48
#define H 48

static float image[W * H * 3];

static vl_volume *make_volume(const uint32_t dims[3], const uint8_t *data)
{
    vl_volume *v = NULL;
    const double spacing[3] = {1, 1, 1};
    if (vl_volume_create(&v, dims, spacing, vl_value_map_for_range(VL_U8, 0, 255)))
        return NULL;
    vl_volume_put_all(v, data, VL_U8);
    return v;
}

static void render(vl_volume *v, const vl_scene *s)
{
    vl_renderer *r = NULL;
    CHECK(vl_renderer_create(&r, v, W, H) == 0);
    CHECK(vl_renderer_prepare(r, s) == 0);
    for (uint32_t t = 0; t < vl_renderer_tile_count(r); t++)
        vl_renderer_render_tile(r, t);
    vl_renderer_read_float(r, image);
    vl_renderer_destroy(r);
}

static double footprint_pixel(const uint32_t dims[3])
{
    double d2 = (double)dims[0] * dims[0] + (double)dims[1] * dims[1] + (double)dims[2] * dims[2];
    return sqrt(d2) / (W < H ? W : H);
}

/* Physical x (or y) of pixel column px under the fit zoom, box centred. */
static double pixel_centre(uint32_t p, uint32_t n_pixels, double pixel, double box)
{
    return 0.5 * box + (p + 0.5 - 0.5 * n_pixels) * pixel;
}

/*
 * A homogeneous cube seen along an axis gives c (1 - (1 - a)^(L/unit)) + bg (1 - a)^(L/unit)
 * at every covered pixel, L = 10 voxels, for every opacity, unit and step, both orders and
 * both interpolations. Tolerance 2e-6: each of the at most 640 steps rounds colour and
 * transmittance by half a Q30 LSB (4.7e-10), 3e-7 in all, and the table's Q30 opacity for
 * 1/64 steps carries a relative error below 1e-6.
 */
static void test_homogeneous(void)
{
    const uint32_t dims[3] = {10, 10, 10};
    static uint8_t data[1000];
    memset(data, 100, sizeof data);
    vl_volume *v = make_volume(dims, data);
    CHECK(v != NULL);
    const double alphas[] = {0, 1e-5, 0.01, 0.5, 0.99, 1};
    const double units[] = {1, 2.5};
    const double steps[] = {1.0 / 64, 0.3, 0.5, 1, 3.7, 16};
    const double colour[3] = {0.9, 0.5, 0.2}, bg[3] = {0.1, 0.2, 0.3};
    double pixel = footprint_pixel(dims);
    double worst = 0;
    for (int order = 0; order < 2; order++)
        for (int interp = 0; interp < 2; interp++)
            for (size_t a = 0; a < sizeof alphas / sizeof *alphas; a++)
                for (size_t u = 0; u < 2; u++)
                    for (size_t st = 0; st < sizeof steps / sizeof *steps; st++) {
                        vl_scene s;
                        vl_scene_defaults(&s);
                        s.render.width = W;
                        s.render.height = H;
                        s.render.step_vox = steps[st];
                        s.render.termination = 0;
                        s.render.order = order ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
                        s.render.interpolation = interp ? VL_NEAREST : VL_TRILINEAR;
                        memcpy(s.render.background, bg, sizeof bg);
                        s.transfer.unit_vox = units[u];
                        s.transfer.n_points = 1;
                        s.transfer.points[0] = (vl_tf_point){100, colour[0], colour[1], colour[2],
                                                             alphas[a]};
                        render(v, &s);
                        double trans = pow(1 - alphas[a], 10.0 / units[u]);
                        for (uint32_t py = 0; py < H; py++)
                            for (uint32_t px = 0; px < W; px++) {
                                double x = pixel_centre(px, W, pixel, 10);
                                double y = pixel_centre(H - 1 - py, H, pixel, 10);
                                int inside = x > 0.01 && x < 9.99 && y > 0.01 && y < 9.99;
                                for (int c = 0; c < 3; c++) {
                                    double want = inside ? colour[c] * (1 - trans) + bg[c] * trans
                                                         : bg[c];
                                    double got = image[(py * W + px) * 3 + c];
                                    double err = fabs(got - want);
                                    if (err > worst)
                                        worst = err;
                                    if (err > 2e-6) {
                                        CHECK_NEAR(got, want, 2e-6);
                                        fprintf(stderr,
                                                "  alpha %g unit %g step %g order %d interp %d "
                                                "pixel %u,%u\n",
                                                alphas[a], units[u], steps[st], order, interp, px,
                                                py);
                                        px = W;
                                        py = H;
                                        c = 3;
                                    }
                                }
                            }
                    }
    printf("homogeneous cube: worst error %.3g\n", worst);
    vl_volume_destroy(v);
}

/*
 * Two layers along z, nearest interpolation: voxels z < 5 hold value 50 (colour A,
 * opacity aA), z >= 5 hold 200 (colour B, opacity aB); the box is 11 deep, so the
 * layer boundary sits at t = 0.5 from the centre plane, where the segments of steps
 * 1, 1/3 and 1/5 end exactly. The eye (+z side) sees 6 voxels of B, then 5 of A:
 * C = cB (1 - TB) + TB (cA (1 - TA) + TA bg), with T = (1 - a)^L.
 * Tolerance 2e-6 as for the homogeneous cube.
 */
static void test_two_layers(void)
{
    const uint32_t dims[3] = {6, 6, 11};
    static uint8_t data[6 * 6 * 11];
    for (uint32_t z = 0; z < 11; z++)
        memset(data + z * 36, z < 5 ? 50 : 200, 36);
    vl_volume *v = make_volume(dims, data);
    const double cA[3] = {1, 0, 0}, cB[3] = {0, 0.5, 1}, aA = 0.3, aB = 0.1;
    const double steps[] = {1, 1.0 / 3, 0.2};
    double pixel = footprint_pixel(dims);
    for (int order = 0; order < 2; order++)
        for (size_t st = 0; st < 3; st++) {
            vl_scene s;
            vl_scene_defaults(&s);
            s.render.width = W;
            s.render.height = H;
            s.render.step_vox = steps[st];
            s.render.termination = 0;
            s.render.interpolation = VL_NEAREST;
            s.render.order = order ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
            s.transfer.n_points = 4;
            s.transfer.points[0] = (vl_tf_point){50, cA[0], cA[1], cA[2], aA};
            s.transfer.points[1] = (vl_tf_point){51, cA[0], cA[1], cA[2], aA};
            s.transfer.points[2] = (vl_tf_point){199, cB[0], cB[1], cB[2], aB};
            s.transfer.points[3] = (vl_tf_point){200, cB[0], cB[1], cB[2], aB};
            render(v, &s);
            double TA = pow(1 - aA, 5), TB = pow(1 - aB, 6);
            uint32_t px = W / 2, py = H / 2;
            double x = pixel_centre(px, W, pixel, 6);
            CHECK(x > 0 && x < 6);
            for (int c = 0; c < 3; c++) {
                double want = cB[c] * (1 - TB) + TB * cA[c] * (1 - TA);
                CHECK_NEAR(image[(py * W + px) * 3 + c], want, 2e-6);
            }
        }
    vl_volume_destroy(v);
}

/* Front-to-back and back-to-front agree on a structured volume with soft transitions,
 * trilinear, within 1e-5: both round each of about 2 x 60 steps by half an LSB, so
 * their difference stays orders of magnitude below 1/255. */
static void test_orders_agree(void)
{
    const uint32_t dims[3] = {20, 17, 23};
    static uint8_t data[20 * 17 * 23];
    for (uint32_t z = 0; z < 23; z++)
        for (uint32_t y = 0; y < 17; y++)
            for (uint32_t x = 0; x < 20; x++)
                data[x + 20 * (y + 17 * z)] = (uint8_t)((x * 37 + y * 91 + z * 53) % 256);
    vl_volume *v = make_volume(dims, data);
    static float ftb[W * H * 3];
    vl_scene s;
    vl_scene_defaults(&s);
    s.render.width = W;
    s.render.height = H;
    s.render.termination = 0;
    s.camera.azimuth_deg = 33;
    s.camera.elevation_deg = -21;
    s.transfer.n_points = 3;
    s.transfer.points[0] = (vl_tf_point){0, 0, 0, 1, 0};
    s.transfer.points[1] = (vl_tf_point){128, 1, 0.5, 0, 0.2};
    s.transfer.points[2] = (vl_tf_point){255, 1, 1, 1, 0.05};
    render(v, &s);
    memcpy(ftb, image, sizeof ftb);
    s.render.order = VL_BACK_TO_FRONT;
    render(v, &s);
    double worst = 0;
    for (size_t i = 0; i < W * H * 3; i++) {
        double d = fabs(ftb[i] - image[i]);
        if (d > worst)
            worst = d;
    }
    printf("front-to-back vs back-to-front: max difference %.3g\n", worst);
    CHECK(worst < 1e-5);
    vl_volume_destroy(v);
}

int main(void)
{
    test_homogeneous();
    test_two_layers();
    test_orders_agree();
    TEST_DONE();
}
