/* Numerical hard cases of geometry: rays on faces, along voxel boundaries and through
 * corners; axis-aligned and exactly diagonal views; the eye inside the volume and on its
 * boundary; volumes of 1x1x1, 1xNxN and extreme aspect ratios. Every preset. */
#include "num_util.h"

static float img[NUM_MAX_SIDE * NUM_MAX_SIDE * 3];

#define DIAG_EL 35.26438968275465 /* atan(1 / sqrt 2) in degrees: the cube's diagonal */

/*
 * A homogeneous volume: every pixel is c (1 - T) + bg T, T = (1 - a)^(L / unit) with L
 * the pixel's analytic path (num_clip on its ray, t >= t_min). Tolerance as in compare,
 * without the value term (every sample has the same value).
 */
static void compare_homogeneous(num_case *c, int p, const vl_volume *vol, const vl_scene *s,
                                const char *what)
{
    const vl_scene_render *rs = &s->render;
    CHECK(num_render(vol, s, img) == 0);
    num_check_range(c, p, img, (size_t)rs->width * rs->height * 3);
    vl_camera cam;
    CHECK(vl_camera_setup(&cam, &s->camera, vl_volume_dims(vol), vl_volume_spacing(vol), rs->width,
                          rs->height) == 0);
    const vl_tf_point *tp = &s->transfer.points[0];
    double col[3] = {tp->r, tp->g, tp->b}, unit = s->transfer.unit_vox * cam.vox_len;
    double rho = -log1p(-tp->opacity) / s->transfer.unit_vox;
    for (uint32_t py = 0; py < rs->height; py++)
        for (uint32_t px = 0; px < rs->width; px++) {
            double o[3], d[3], t0, t1, L = 0;
            vl_camera_ray(&cam, px, py, o, d);
            if (num_clip(cam.box, o, d, cam.t_min, &t0, &t1))
                L = t1 - t0;
            double T = pow(1 - tp->opacity, L / unit);
            double tol = num_tol_round(p, L / (rs->step_vox * cam.vox_len) + 2) + rho / 65536;
            for (int ch = 0; ch < 3; ch++)
                num_expect(c, p, img[(py * rs->width + px) * 3 + ch],
                           col[ch] * (1 - T) + rs->background[ch] * T, tol,
                           "%s az %g el %g step %g path %.9g pixel %u,%u", what,
                           s->camera.azimuth_deg, s->camera.elevation_deg, rs->step_vox, L, px, py);
        }
}

static void homogeneous_scene(vl_scene *s, uint32_t w, uint32_t h, int p, double alpha)
{
    num_scene(s, w, h, p);
    s->render.background[0] = 0.1;
    s->render.background[1] = 0.2;
    s->render.background[2] = 0.3;
    s->transfer.n_points = 1;
    s->transfer.points[0] = (vl_tf_point){100, 0.9, 0.5, 0.2, alpha};
}

static vl_volume *filled_u8(const uint32_t dims[3], const double sp[3], uint8_t value)
{
    size_t n = (size_t)dims[0] * dims[1] * dims[2];
    uint8_t *d = malloc(n);
    memset(d, value, n);
    vl_volume *v = num_volume(dims, sp, vl_value_map_for_type(VL_U8), d, VL_U8);
    free(d);
    return v;
}

/*
 * Orthographic rays whose pixel centres land exactly on the planes x = k s and y = j s:
 * N = 7, W = N + 3 and one voxel per pixel put pixel 1 on the face 0, so the rays run along voxel boundaries, along the faces x = 0 and x = N s (which belong
 * to the box), along the box's edges and through its corners, and one pixel outside.
 * Data vary across the boundaries (20 + 40 ((x + 2y + 3z) mod 4)), a smooth transfer
 * function; seen along each axis, at spacings 1, 0.5 and 3. Trilinear rays on a boundary
 * average the columns around them; nearest ones take either side (compare's variants).
 * The face rays of a homogeneous box must see the full length (homogeneous check).
 * N is odd so that no sample along the ray sits on a voxel boundary (the k = 0 sample is
 * on the centre plane, at a voxel centre) at the nearest steps 1, 1/3, 1/5 and 0.7:
 * there the renderer's accumulated Q32 position may break the tie either way.
 */
static void test_boundaries(void)
{
    num_case c;
    num_case_begin(&c, "rays on faces, boundaries, corners");
    const uint32_t dims[3] = {7, 7, 7};
    uint8_t data[343];
    double values[343];
    for (int i = 0; i < 343; i++)
        values[i] = data[i] = (uint8_t)(20 + 40 * ((i % 7 + 2 * (i / 7 % 7) + 3 * (i / 49)) % 4));
    vl_scene_transfer tf = {1, 3, {{0, 0, 0, 1, 0.05}, {100, 1, 0.5, 0, 0.3}, {160, 1, 1, 1, 0.6}}};
    const double spacings[] = {1, 0.5, 3};
    const double views[][2] = {{0, 0}, {90, 0}, {180, 0}, {270, 0}, {0, 90}, {0, -90}};
    const double steps[] = {1, 0.5, 1.0 / 3, 2.5}, nearest_steps[] = {1, 0.7, 1.0 / 3, 0.2};
    for (int si = 0; si < 3; si++) {
        double sp[3] = {spacings[si], spacings[si], spacings[si]};
        vl_volume *v = num_volume(dims, sp, vl_value_map_for_type(VL_U8), data, VL_U8);
        vl_volume *hv = filled_u8(dims, sp, 100);
        setup u;
        setup_init(&u, v, values, &tf, 1.0 / 256);
        u.bg[0] = 0.2, u.bg[1] = 0.4, u.bg[2] = 0.6;
        for (int p = 0; p < NUM_PRESETS; p++)
            for (int vi = 0; vi < 6; vi++)
                for (int k = 0; k < 8; k++) {
                    vl_scene s;
                    num_scene(&s, 10, 10, p);
                    s.camera.pixel_size_fit = 0;
                    s.camera.pixel_size_vox = 1;
                    s.camera.azimuth_deg = views[vi][0];
                    s.camera.elevation_deg = views[vi][1];
                    s.render.interpolation = k & 4 ? VL_NEAREST : VL_TRILINEAR;
                    s.render.step_vox = k & 4 ? nearest_steps[k % 4] : steps[k % 4];
                    s.render.order = (k + vi) & 1 ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
                    memcpy(s.render.background, u.bg, sizeof u.bg);
                    s.transfer = tf;
                    if (p == 0 && k == 0) {
                        /* the test is what it claims: pixel 1's ray lies on a face plane */
                        vl_camera cam;
                        double o[3], d[3];
                        vl_camera_setup(&cam, &s.camera, dims, sp, 10, 10);
                        vl_camera_ray(&cam, 1, 1, o, d);
                        int on = 0;
                        for (int a = 0; a < 3; a++)
                            on += d[a] == 0 && (o[a] == 0 || o[a] == 7 * sp[a]);
                        CHECK(on == 2);
                    }
                    compare(&c, p, &u, &s, 1, "boundaries");
                    vl_scene hs;
                    homogeneous_scene(&hs, 10, 10, p, 0.4);
                    hs.camera = s.camera;
                    hs.render.step_vox = s.render.step_vox;
                    hs.render.interpolation = s.render.interpolation;
                    compare_homogeneous(&c, p, hv, &hs, "homogeneous boundaries");
                }
        vl_volume_destroy(v);
        vl_volume_destroy(hv);
    }
    num_case_end(&c);
}

/*
 * Axis-aligned and exactly diagonal views of a homogeneous 8^3 cube (W = H = 33, so the
 * centre pixel's ray passes through the centre): along the diagonal (azimuth 45 + k 90,
 * elevation +-35.2643...) the centre ray runs corner to corner, L = sqrt(3) 8; every
 * other pixel against its analytic path. Also a random 9^3 cube along the diagonal
 * against the double sum over the same samples (odd, so that the centre plane's samples
 * are not on voxel boundaries, where nearest could break the tie either way).
 */
static void test_diagonal(void)
{
    num_case c;
    num_case_begin(&c, "axis and diagonal views");
    const uint32_t dims[3] = {8, 8, 8};
    const double sp[3] = {1, 1, 1};
    vl_volume *hv = filled_u8(dims, sp, 100);
    const uint32_t rdims[3] = {9, 9, 9};
    uint8_t data[729];
    double values[729];
    uint64_t seed = 7;
    for (int i = 0; i < 729; i++)
        values[i] = data[i] = (uint8_t)(num_rand(&seed) >> 56);
    vl_volume *v = num_volume(rdims, sp, vl_value_map_for_type(VL_U8), data, VL_U8);
    vl_scene_transfer tf = {
        1, 3, {{0, 0.2, 0.2, 1, 0.02}, {128, 1, 0.6, 0.1, 0.15}, {255, 1, 1, 1, 0.4}}};
    setup u;
    setup_init(&u, v, values, &tf, 1.0 / 256);
    const double views[][2] = {{45, DIAG_EL},  {135, -DIAG_EL}, {-45, DIAG_EL},
                               {225, DIAG_EL}, {0, 0},          {90, 0},
                               {180, 0},       {0, 90},         {0, -90}};
    for (int p = 0; p < NUM_PRESETS; p++)
        for (int vi = 0; vi < 9; vi++)
            for (int k = 0; k < 4; k++) {
                vl_scene s;
                homogeneous_scene(&s, 33, 33, p, 0.3);
                s.camera.azimuth_deg = views[vi][0];
                s.camera.elevation_deg = views[vi][1];
                s.render.step_vox = k & 1 ? 1.0 / 3 : 0.5;
                s.render.interpolation = k & 2 ? VL_NEAREST : VL_TRILINEAR;
                s.render.order = vi & 1 ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
                vl_camera cam;
                double o[3], d[3], t0 = 0, t1 = 0;
                vl_camera_setup(&cam, &s.camera, dims, sp, 33, 33);
                vl_camera_ray(&cam, 16, 16, o, d);
                CHECK(num_clip(cam.box, o, d, cam.t_min, &t0, &t1));
                if (p == 0 && k == 0)
                    CHECK_NEAR(t1 - t0, vi < 4 ? sqrt(3.0) * 8 : 8, 1e-9);
                compare_homogeneous(&c, p, hv, &s, "homogeneous");
                if (vi < 4) {
                    s.transfer = tf;
                    compare(&c, p, &u, &s, 0, "random diagonal");
                }
            }
    num_case_end(&c);
    vl_volume_destroy(v);
    vl_volume_destroy(hv);
}

/*
 * The eye inside the volume (perspective, distance 0: at the centre) and on its
 * boundary (distance = half the box along the view axis: on the face), fov 60 and 120:
 * each pixel's path from the eye to the exit face, from its known ray direction.
 * Homogeneous boxes 8^3 and 12 x 8 x 6 with spacing (1, 0.5, 2).
 */
static void test_eye_inside(void)
{
    num_case c;
    num_case_begin(&c, "eye inside and on boundary");
    const uint32_t dims[2][3] = {{8, 8, 8}, {12, 8, 6}};
    const double sps[2][3] = {{1, 1, 1}, {1, 0.5, 2}};
    for (int b = 0; b < 2; b++) {
        vl_volume *hv = filled_u8(dims[b], sps[b], 100);
        double box[3];
        for (int a = 0; a < 3; a++)
            box[a] = dims[b][a] * sps[b][a];
        const double views[][2] = {{0, 0}, {90, 0}, {30, 20}, {200, -50}};
        for (int p = 0; p < NUM_PRESETS; p++)
            for (int vi = 0; vi < 4; vi++)
                for (int k = 0; k < 8; k++) {
                    vl_scene s;
                    homogeneous_scene(&s, 17, 15, p, 0.2);
                    s.camera.projection = VL_PERSPECTIVE;
                    s.camera.distance_fit = 0;
                    s.camera.azimuth_deg = views[vi][0];
                    s.camera.elevation_deg = views[vi][1];
                    s.camera.fov_deg = k & 1 ? 120 : 60;
                    s.render.step_vox = k & 2 ? 0.3 : 1;
                    s.render.order = k & 4 ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
                    s.render.interpolation = (k + vi) & 1 ? VL_NEAREST : VL_TRILINEAR;
                    int on_face = k & 4;
                    double half = vi == 0   ? box[2] / 2
                                  : vi == 1 ? box[0] / 2
                                            : 0.5 * fmin(box[0], fmin(box[1], box[2]));
                    s.camera.distance = on_face ? half : 0;
                    if (on_face && vi < 2) {
                        vl_camera cam;
                        vl_camera_setup(&cam, &s.camera, dims[b], sps[b], 17, 15);
                        CHECK(cam.eye[vi == 0 ? 2 : 0] == box[vi == 0 ? 2 : 0]);
                    }
                    compare_homogeneous(&c, p, hv, &s, on_face ? "eye on face" : "eye at centre");
                }
        vl_volume_destroy(hv);
    }
    num_case_end(&c);
}

/*
 * 1 x 1 x 1 (spacing 1 and (2, 0.5, 3)), 1 x 9 x 9 with random data, and the extreme
 * 256 x 1 x 3 with spacing (1, 0.01, 100) (a box 256 x 0.01 x 300, the voxel unit 0.01:
 * up to 30000 units along a ray), homogeneous against analytic paths and random against
 * the double sum over the same samples; axis, diagonal, oblique and perspective views.
 */
static void test_shapes(void)
{
    num_case c;
    num_case_begin(&c, "1x1x1, 1xNxN, 256x1x3");
    const double views[][2] = {{0, 0}, {90, 0}, {0, 90}, {45, DIAG_EL}, {30, 20}, {200, -40}};
    /* 1 x 1 x 1 */
    const uint32_t one[3] = {1, 1, 1};
    const double one_sp[2][3] = {{1, 1, 1}, {2, 0.5, 3}};
    for (int b = 0; b < 2; b++) {
        vl_volume *hv = filled_u8(one, one_sp[b], 100);
        for (int p = 0; p < NUM_PRESETS; p++)
            for (int vi = 0; vi < 6; vi++)
                for (int k = 0; k < 4; k++) {
                    vl_scene s;
                    homogeneous_scene(&s, 15, 15, p, 0.6);
                    s.camera.azimuth_deg = views[vi][0];
                    s.camera.elevation_deg = views[vi][1];
                    s.camera.projection = k & 2 ? VL_PERSPECTIVE : VL_ORTHOGRAPHIC;
                    s.render.step_vox = k & 1 ? 0.1 : 2;
                    s.render.interpolation = k & 1 ? VL_NEAREST : VL_TRILINEAR;
                    compare_homogeneous(&c, p, hv, &s, "1x1x1");
                }
        vl_volume_destroy(hv);
    }
    /* 1 x 9 x 9 */
    const uint32_t flat[3] = {1, 9, 9};
    const double flat_sp[3] = {1, 1, 1};
    uint8_t data[81];
    double values[81];
    uint64_t seed = 3;
    for (int i = 0; i < 81; i++)
        values[i] = data[i] = (uint8_t)(num_rand(&seed) >> 56);
    vl_volume *v = num_volume(flat, flat_sp, vl_value_map_for_type(VL_U8), data, VL_U8);
    vl_scene_transfer tf = {
        1, 3, {{0, 0.2, 0.2, 1, 0.05}, {128, 1, 0.6, 0.1, 0.3}, {255, 1, 1, 1, 0.7}}};
    setup u;
    setup_init(&u, v, values, &tf, 1.0 / 256);
    u.bg[2] = 0.5;
    for (int p = 0; p < NUM_PRESETS; p++)
        for (int vi = 0; vi < 6; vi++)
            for (int k = 0; k < 4; k++) {
                vl_scene s;
                num_scene(&s, 15, 15, p);
                s.camera.azimuth_deg = views[vi][0];
                s.camera.elevation_deg = views[vi][1];
                s.camera.projection = k & 2 ? VL_PERSPECTIVE : VL_ORTHOGRAPHIC;
                s.render.step_vox = k & 1 ? 1.0 / 3 : 1;
                s.render.interpolation = k & 1 ? VL_NEAREST : VL_TRILINEAR;
                s.render.background[2] = 0.5;
                s.transfer = tf;
                compare(&c, p, &u, &s, 1, "1x9x9");
            }
    vl_volume_destroy(v);
    /* 256 x 1 x 3, spacing 1 0.01 100 */
    const uint32_t ext[3] = {256, 1, 3};
    const double ext_sp[3] = {1, 0.01, 100};
    vl_volume *hv = filled_u8(ext, ext_sp, 100);
    uint8_t edata[768];
    double evalues[768];
    for (int i = 0; i < 768; i++)
        evalues[i] = edata[i] = (uint8_t)(num_rand(&seed) >> 56);
    vl_volume *ev = num_volume(ext, ext_sp, vl_value_map_for_type(VL_U8), edata, VL_U8);
    vl_scene_transfer etf = {1, 2, {{0, 0, 0.5, 1, 1e-5}, {255, 1, 0.5, 0, 2e-4}}};
    setup eu;
    setup_init(&eu, ev, evalues, &etf, 1.0 / 256);
    for (int p = 0; p < NUM_PRESETS; p++)
        for (int vi = 0; vi < 6; vi++)
            for (int k = 0; k < 2; k++) {
                vl_scene s;
                homogeneous_scene(&s, 17, 17, p, 1e-4);
                s.camera.azimuth_deg = views[vi][0];
                s.camera.elevation_deg = views[vi][1];
                s.render.step_vox = k ? 16 : 0.5;
                s.render.interpolation = k ? VL_NEAREST : VL_TRILINEAR;
                compare_homogeneous(&c, p, hv, &s, "256x1x3");
                /* trilinear only: the x = 128 centre plane is a voxel boundary (nearest tie) */
                s.transfer = etf;
                s.render.interpolation = VL_TRILINEAR;
                s.render.width = s.render.height = 9;
                compare(&c, p, &eu, &s, 1, "256x1x3 random");
            }
    vl_volume_destroy(hv);
    vl_volume_destroy(ev);
    num_case_end(&c);
}

int main(void)
{
    test_boundaries();
    test_diagonal();
    test_eye_inside();
    test_shapes();
    TEST_DONE();
}
