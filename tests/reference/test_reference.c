/* Tests of the reference renderer: analytic answers, an independent brute-force
 * integrator, convergence in the substep, thread independence. `test_reference NAME`. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "reference.h"
#include "tf.h"
#include "vl_error.h"

#define TEST_PI 3.14159265358979323846

static int failures;

#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            failures++;                                                                            \
            fprintf(stderr, "%s:%d: ", __FILE__, __LINE__);                                        \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fprintf(stderr, "\n");                                                                 \
        }                                                                                          \
    } while (0)

/* ---- helpers -------------------------------------------------------------------- */

typedef double (*field_fn)(int x, int y, int z, void *ctx);

static vl_raw_volume make_volume(uint32_t nx, uint32_t ny, uint32_t nz, double sx, double sy,
                                 double sz, vl_sample_type type, field_fn f, void *ctx)
{
    vl_raw_volume v;
    memset(&v, 0, sizeof v);
    v.dims[0] = nx;
    v.dims[1] = ny;
    v.dims[2] = nz;
    v.spacing[0] = sx;
    v.spacing[1] = sy;
    v.spacing[2] = sz;
    v.type = type;
    size_t n = (size_t)nx * ny * nz;
    v.data = malloc(n * (type == VL_U8 ? 1 : type == VL_U16 ? 2 : 4));
    v.data_min = HUGE_VAL;
    v.data_max = -HUGE_VAL;
    for (uint32_t z = 0; z < nz; z++)
        for (uint32_t y = 0; y < ny; y++)
            for (uint32_t x = 0; x < nx; x++) {
                size_t i = x + (size_t)nx * (y + (size_t)ny * z);
                double val = f((int)x, (int)y, (int)z, ctx);
                if (type == VL_U8)
                    ((uint8_t *)v.data)[i] = (uint8_t)val;
                else if (type == VL_U16)
                    ((uint16_t *)v.data)[i] = (uint16_t)val;
                else
                    ((float *)v.data)[i] = (float)val;
                double stored = vl_raw_volume_value(&v, i);
                if (stored < v.data_min)
                    v.data_min = stored;
                if (stored > v.data_max)
                    v.data_max = stored;
            }
    return v;
}

static double field_const(int x, int y, int z, void *ctx)
{
    (void)x, (void)y, (void)z;
    return *(double *)ctx;
}

/* Two layers along z: 0 below slice `split`, 1 from it on. */
static double field_layers(int x, int y, int z, void *ctx)
{
    (void)x, (void)y;
    return z >= *(int *)ctx ? 1.0 : 0.0;
}

static void tf_set(vl_scene *s, int n, const vl_tf_point *p, double unit_vox)
{
    s->transfer.n_points = n;
    memcpy(s->transfer.points, p, n * sizeof *p);
    s->transfer.unit_vox = unit_vox;
}

/* A transfer function that is constant: colour c, opacity a. */
static void tf_constant(vl_scene *s, const double c[3], double a, double unit_vox)
{
    vl_tf_point p[2] = {{-1e9, c[0], c[1], c[2], a}, {1e9, c[0], c[1], c[2], a}};
    tf_set(s, 2, p, unit_vox);
}

static void scene_basic(vl_scene *s, uint32_t w, uint32_t h)
{
    vl_scene_defaults(s);
    s->render.width = w;
    s->render.height = h;
}

static vl_reference *make_ref(const vl_scene *s, const vl_raw_volume *v, double substep)
{
    vl_reference_opts o;
    vl_reference_opts_defaults(&o);
    if (substep > 0)
        o.substep_vox = substep;
    vl_reference *r = NULL;
    int err = vl_reference_create(&r, s, v, &o);
    CHECK(err == 0, "vl_reference_create: %s", vl_strerror(err));
    return r;
}

static double emission(double c, double alpha, double len_vox, double unit_vox)
{
    if (alpha >= 1)
        return c;
    return c * (1.0 - pow(1.0 - alpha, len_vox / unit_vox));
}

/* Every pixel of a homogeneous volume against c (1 - (1 - a)^(L / unit)) + T bg, with L
 * the pixel ray's path through the box in voxels. Returns the largest error. */
static double check_homogeneous_image(const vl_scene *s, const vl_raw_volume *v, const double c[3],
                                      double a, double expect_len_vox)
{
    size_t n = (size_t)s->render.width * s->render.height;
    float *img = malloc(n * 3 * sizeof *img);
    int err = vl_reference_render(s, v, NULL, img);
    CHECK(err == 0, "render: %s", vl_strerror(err));
    vl_reference *r = make_ref(s, v, 0);
    const vl_camera *cam = vl_reference_camera(r);
    double worst = 0;
    int covered = 0;
    for (uint32_t y = 0; y < s->render.height; y++)
        for (uint32_t x = 0; x < s->render.width; x++) {
            double o[3], d[3], t0, t1, L = 0;
            vl_camera_ray(cam, x, y, o, d);
            if (vl_box_clip(cam->box, o, d, cam->t_min, &t0, &t1)) {
                L = (t1 - t0) / cam->vox_len;
                covered++;
                if (expect_len_vox > 0)
                    CHECK(fabs(L - expect_len_vox) < 1e-9, "pixel %u,%u: path %.12g voxels, not %g",
                          x, y, L, expect_len_vox);
            }
            double T = L > 0 ? (a >= 1 ? 0 : pow(1 - a, L / s->transfer.unit_vox)) : 1;
            for (int k = 0; k < 3; k++) {
                double want = (L > 0 ? emission(c[k], a, L, s->transfer.unit_vox) : 0) +
                              T * s->render.background[k];
                double got = img[3 * ((size_t)y * s->render.width + x) + k];
                double e = fabs(got - want);
                if (e > worst)
                    worst = e;
            }
        }
    CHECK(covered > 0, "no pixel sees the volume");
    vl_reference_destroy(r);
    free(img);
    return worst;
}

/* ---- analytic: homogeneous volumes ---------------------------------------------- */

static const double alphas[] = {0, 1e-5, 0.01, 0.5, 0.99, 1};
static const double units[] = {1, 0.5, 3.7};

/* A float image holds values <= 1 to 6e-8; the integration of a homogeneous region is a
 * closed form, so 2e-7 on the image and 1e-12 on a double ray leave room only for
 * rounding, not for any integration error. */
#define TOL_IMAGE 2e-7
#define TOL_RAY 1e-12

static void test_homogeneous(void)
{
    double c[3] = {0.9, 0.5, 0.2};
    /* u8 with anisotropic spacing: vox_len is 1, the z path 10 * 2 = 20 voxels */
    double value = 77;
    vl_raw_volume v = make_volume(8, 6, 10, 1.0, 1.25, 2.0, VL_U8, field_const, &value);
    for (size_t ia = 0; ia < sizeof alphas / sizeof alphas[0]; ia++)
        for (size_t iu = 0; iu < sizeof units / sizeof units[0]; iu++) {
            vl_scene s;
            scene_basic(&s, 24, 20);
            tf_constant(&s, c, alphas[ia], units[iu]);
            double e = check_homogeneous_image(&s, &v, c, alphas[ia], 20.0);
            CHECK(e <= TOL_IMAGE, "along z, alpha %g unit %g: error %g", alphas[ia], units[iu], e);
            /* along x (azimuth 90): 8 voxels */
            s.camera.azimuth_deg = 90;
            e = check_homogeneous_image(&s, &v, c, alphas[ia], 8.0);
            CHECK(e <= TOL_IMAGE, "along x, alpha %g unit %g: error %g", alphas[ia], units[iu], e);
            /* one double ray down the z axis */
            vl_reference *r = make_ref(&s, &v, 0);
            double o[3] = {4, 3.75, 50}, d[3] = {0, 0, -1}, rgb[3], T;
            vl_reference_ray(r, o, d, -HUGE_VAL, rgb, &T, NULL);
            for (int k = 0; k < 3; k++)
                CHECK(fabs(rgb[k] - emission(c[k], alphas[ia], 20, units[iu])) <= TOL_RAY,
                      "ray, alpha %g unit %g: %.15g vs %.15g", alphas[ia], units[iu], rgb[k],
                      emission(c[k], alphas[ia], 20, units[iu]));
            vl_reference_destroy(r);
        }
    free(v.data);

    /* float data with a ramp transfer function evaluated mid-ramp */
    value = 0.25;
    vl_raw_volume f = make_volume(5, 7, 9, 0.5, 0.5, 0.5, VL_F32, field_const, &value);
    vl_scene s;
    scene_basic(&s, 16, 16);
    vl_tf_point p[2] = {{0, 0.2, 0.4, 1.0, 0.0}, {1, 0.6, 0.0, 0.2, 0.8}};
    tf_set(&s, 2, p, 2.0);
    double cm[3] = {0.3, 0.3, 0.8};
    double e = check_homogeneous_image(&s, &f, cm, 0.2, 9.0);
    CHECK(e <= TOL_IMAGE, "ramp transfer function: error %g", e);
    /* one slice thick: the whole z extent is the clamped shell, path 3 voxels */
    vl_raw_volume thin = make_volume(5, 4, 1, 1, 1, 3, VL_F32, field_const, &value);
    e = check_homogeneous_image(&s, &thin, cm, 0.2, 3.0);
    CHECK(e <= TOL_IMAGE, "one slice: error %g", e);
    free(thin.data);
    /* the scene's rescale: stored 0.25 is 2 * 0.25 - 0.3 = 0.2 data units */
    s.volume.slope = 2;
    s.volume.intercept = -0.3;
    double cr[3] = {0.28, 0.32, 0.84};
    e = check_homogeneous_image(&s, &f, cr, 0.16, 9.0);
    CHECK(e <= TOL_IMAGE, "slope and intercept: error %g", e);
    s.render.interpolation = VL_NEAREST;
    e = check_homogeneous_image(&s, &f, cr, 0.16, 9.0);
    CHECK(e <= TOL_IMAGE, "slope and intercept, nearest: error %g", e);
    free(f.data);
}

/* A ray along the cube's diagonal: path sqrt(3) N voxels. */
static void test_diagonal(void)
{
    double c[3] = {0.3, 0.7, 1.0}, value = 100;
    vl_raw_volume v = make_volume(8, 8, 8, 1.5, 1.5, 1.5, VL_U16, field_const, &value);
    for (size_t ia = 0; ia < sizeof alphas / sizeof alphas[0]; ia++) {
        vl_scene s;
        scene_basic(&s, 32, 32);
        tf_constant(&s, c, alphas[ia], 1.0);
        vl_reference *r = make_ref(&s, &v, 0);
        double o[3] = {-3, -3, -3}, k3 = 1.0 / sqrt(3.0), d[3] = {k3, k3, k3}, rgb[3];
        vl_reference_ray(r, o, d, -HUGE_VAL, rgb, NULL, NULL);
        for (int k = 0; k < 3; k++)
            CHECK(fabs(rgb[k] - emission(c[k], alphas[ia], sqrt(3.0) * 8, 1)) <= 1e-12,
                  "diagonal, alpha %g: %.15g", alphas[ia], rgb[k]);
        vl_reference_destroy(r);
        /* a camera on the diagonal: every pixel against its own path length */
        s.camera.azimuth_deg = 45;
        s.camera.elevation_deg = 35.26438968275465;
        double e = check_homogeneous_image(&s, &v, c, alphas[ia], 0);
        CHECK(e <= TOL_IMAGE, "diagonal view, alpha %g: error %g", alphas[ia], e);
    }
    free(v.data);
}

/* Perspective with the eye at the centre: the path is the distance to the exit face. */
static void test_inside(void)
{
    double c[3] = {1.0, 0.6, 0.1}, value = 0.5;
    vl_raw_volume v = make_volume(10, 10, 10, 1, 1, 1, VL_F32, field_const, &value);
    for (size_t ia = 0; ia < sizeof alphas / sizeof alphas[0]; ia++) {
        vl_scene s;
        scene_basic(&s, 20, 16);
        s.camera.projection = VL_PERSPECTIVE;
        s.camera.distance_fit = 0;
        s.camera.distance = 0;
        s.camera.fov_deg = 60;
        tf_constant(&s, c, alphas[ia], 0.5);
        double e = check_homogeneous_image(&s, &v, c, alphas[ia], 0);
        CHECK(e <= TOL_IMAGE, "eye inside, alpha %g: error %g", alphas[ia], e);
        vl_reference *r = make_ref(&s, &v, 0);
        double o[3] = {5, 5, 5}, d[3] = {0, 0, -1}, rgb[3];
        vl_reference_ray(r, o, d, 0, rgb, NULL, NULL);
        for (int k = 0; k < 3; k++)
            CHECK(fabs(rgb[k] - emission(c[k], alphas[ia], 5, 0.5)) <= TOL_RAY,
                  "centre to face, alpha %g: %.15g", alphas[ia], rgb[k]);
        /* the eye 2 voxels inside the +x face, looking at it */
        double o2[3] = {8, 4, 6}, d2[3] = {1, 0, 0};
        vl_reference_ray(r, o2, d2, 0, rgb, NULL, NULL);
        for (int k = 0; k < 3; k++)
            CHECK(fabs(rgb[k] - emission(c[k], alphas[ia], 2, 0.5)) <= TOL_RAY,
                  "2 voxels to the face, alpha %g: %.15g", alphas[ia], rgb[k]);
        vl_reference_destroy(r);
    }
    free(v.data);
}

/* B + T * background; outside the box the background itself; opacity 1 hides it. */
static void test_background(void)
{
    double c[3] = {0.5, 0.25, 0.125}, value = 3;
    vl_raw_volume v = make_volume(6, 6, 6, 1, 1, 1, VL_U8, field_const, &value);
    const double a[] = {0, 0.3, 1};
    for (int i = 0; i < 3; i++) {
        vl_scene s;
        scene_basic(&s, 18, 18);
        s.render.background[0] = 0.2;
        s.render.background[1] = 0.4;
        s.render.background[2] = 0.6;
        tf_constant(&s, c, a[i], 1);
        double e = check_homogeneous_image(&s, &v, c, a[i], 6);
        CHECK(e <= TOL_IMAGE, "background, alpha %g: error %g", a[i], e);
        vl_reference *r = make_ref(&s, &v, 0);
        double o[3] = {3, 3, 9}, d[3] = {0, 0, -1}, rgb[3], T;
        vl_reference_ray(r, o, d, -HUGE_VAL, rgb, &T, NULL);
        double want_T = a[i] >= 1 ? 0 : pow(1 - a[i], 6);
        CHECK(fabs(T - want_T) <= 1e-15, "transmittance %g, not %g", T, want_T);
        o[0] = -1; /* misses the box */
        vl_reference_ray(r, o, d, -HUGE_VAL, rgb, &T, NULL);
        CHECK(T == 1 && rgb[0] == 0.2 && rgb[1] == 0.4 && rgb[2] == 0.6,
              "a miss is the background");
        vl_reference_destroy(r);
    }
    free(v.data);
}

/* ---- layers --------------------------------------------------------------------- */

/*
 * Values 0 in slices 0..7 and 1 in slices 8..15 (spacing 1, box z in [0, 16]). Between
 * the centres z = 7.5 and 8.5 the trilinear value runs linearly from 0 to 1.
 * (a) A step at 0.5 (two points at the same value) puts the boundary exactly at z = 8:
 *     two sharp slabs of 8 voxels, exact for any colours and opacities, also along a
 *     tilted ray (slab paths 8 / cos theta) - this checks that the reference finds the
 *     step inside a piece instead of smearing it over a substep.
 * (b) A linear ramp from layer A's opacity to B's with one colour: the transition zone's
 *     optical depth has the closed form int -ln(u) for u linear, and B = c (1 - e^-tau).
 */
static void test_layers(void)
{
    int split = 8;
    vl_raw_volume v = make_volume(16, 16, 16, 1, 1, 1, VL_F32, field_layers, &split);
    const double pa[][2] = {{0.1, 0.3}, {0.5, 0.01}, {0.99, 0.2}, {1e-5, 0.9}, {0.3, 1}};
    double cA[3] = {1, 0.2, 0}, cB[3] = {0, 0.5, 1};
    for (size_t i = 0; i < sizeof pa / sizeof pa[0]; i++) {
        double aA = pa[i][0], aB = pa[i][1];
        vl_scene s;
        scene_basic(&s, 8, 8);
        vl_tf_point p[2] = {{0.5, cA[0], cA[1], cA[2], aA}, {0.5, cB[0], cB[1], cB[2], aB}};
        tf_set(&s, 2, p, 1.0);
        vl_reference *r = make_ref(&s, &v, 0);
        for (int tilt = 0; tilt < 3; tilt++) {
            double th = tilt * 10.0 * TEST_PI / 180.0, L = 8.0 / cos(th);
            double o[3] = {8 - 20 * sin(th), 8, 8 + 20 * cos(th)};
            double d[3] = {sin(th), 0, -cos(th)}, rgb[3];
            vl_reference_ray(r, o, d, -HUGE_VAL, rgb, NULL, NULL);
            double TB = aB >= 1 ? 0 : pow(1 - aB, L);
            for (int k = 0; k < 3; k++) {
                double want = emission(cB[k], aB, L, 1) + TB * emission(cA[k], aA, L, 1);
                CHECK(fabs(rgb[k] - want) <= 1e-12, "step layers %g/%g tilt %d: %.15g vs %.15g", aA,
                      aB, tilt, rgb[k], want);
            }
        }
        vl_reference_destroy(r);

        if (aA >= 1 || aB >= 1)
            continue;
        vl_tf_point q[2] = {{0, 0.7, 0.7, 0.7, aA}, {1, 0.7, 0.7, 0.7, aB}};
        tf_set(&s, 2, q, 1.0);
        r = make_ref(&s, &v, 0);
        double uA = 1 - aA, uB = 1 - aB;
        double trans = uA == uB ? -log(uA) : -(uB * log(uB) - uB - uA * log(uA) + uA) / (uB - uA);
        double tau = 7.5 * -log(uA) + 7.5 * -log(uB) + trans;
        double o[3] = {3.3, 4.1, 30}, d[3] = {0, 0, -1}, rgb[3];
        vl_reference_ray(r, o, d, -HUGE_VAL, rgb, NULL, NULL);
        double want = 0.7 * -expm1(-tau);
        /* Gauss on an analytic rho: the error is far below the 1e-5 ground-truth budget */
        CHECK(fabs(rgb[0] - want) <= 1e-10, "ramp layers %g/%g: %.15g vs %.15g (tau %g)", aA, aB,
              rgb[0], want, tau);
        vl_reference_destroy(r);
    }
    free(v.data);
}

/* ---- an independent brute-force integrator -------------------------------------- */

/* Trilinear value at a physical point, written from the conventions alone. */
static double brute_value(const vl_raw_volume *v, const double p[3])
{
    int i0[3], i1[3];
    double f[3];
    for (int a = 0; a < 3; a++) {
        double u = p[a] / v->spacing[a] - 0.5, n1 = v->dims[a] - 1.0;
        if (u < 0)
            u = 0;
        if (u > n1)
            u = n1;
        i0[a] = (int)floor(u);
        if (i0[a] > (int)n1 - 1)
            i0[a] = n1 > 0 ? (int)n1 - 1 : 0;
        i1[a] = n1 > 0 ? i0[a] + 1 : 0;
        f[a] = u - i0[a];
    }
    double sum = 0;
    for (int k = 0; k < 8; k++) {
        int x = k & 1 ? i1[0] : i0[0], y = k & 2 ? i1[1] : i0[1], z = k & 4 ? i1[2] : i0[2];
        double w = (k & 1 ? f[0] : 1 - f[0]) * (k & 2 ? f[1] : 1 - f[1]) *
                   (k & 4 ? f[2] : 1 - f[2]);
        sum += w * vl_raw_volume_value(v, x + (size_t)v->dims[0] * (y + (size_t)v->dims[1] * z));
    }
    return sum;
}

/* Midpoint samples with exact per-step exponentials: O(h^2) where rho is smooth, O(h)
 * at a transfer-function step; n steps over [t0, t1]. vox_len = 1 in these tests. */
static void brute_ray(const vl_raw_volume *v, const vl_scene_transfer *tf, const double o[3],
                      const double d[3], double t0, double t1, long n, double rgb[3])
{
    double T = 1, B[3] = {0, 0, 0}, h = (t1 - t0) / n;
    for (long i = 0; i < n && T > 0; i++) {
        double t = t0 + (i + 0.5) * h, p[3], rgba[4];
        for (int a = 0; a < 3; a++)
            p[a] = o[a] + t * d[a];
        vl_tf_eval(tf, brute_value(v, p), rgba);
        double rho = vl_tf_extinction(rgba[3], tf->unit_vox);
        double absorbed = isinf(rho) ? 1 : -expm1(-rho * h);
        for (int k = 0; k < 3; k++)
            B[k] += T * rgba[k] * absorbed;
        T *= 1 - absorbed;
    }
    for (int k = 0; k < 3; k++)
        rgb[k] = B[k];
}

static double field_smooth(int x, int y, int z, void *ctx)
{
    (void)ctx;
    return 0.5 + 0.3 * sin(0.9 * x + 0.3) * cos(0.7 * y - 0.2) + 0.2 * sin(1.3 * z + 0.5 * x);
}

/* Random-ish oblique rays through a smooth field, a transfer function with ramps, kinks,
 * a step and an opacity-1 point, against the brute-force integrator at 4e6 steps. */
static void test_brute(void)
{
    vl_raw_volume v = make_volume(9, 7, 11, 1, 1, 1, VL_F32, field_smooth, NULL);
    vl_scene s;
    scene_basic(&s, 4, 4);
    vl_tf_point smooth[] = {{0.2, 0, 0, 0, 0},
                            {0.35, 1, 0.2, 0, 0.4},
                            {0.5, 0.2, 1, 0.3, 0.05},
                            {0.7, 0.1, 0.3, 1, 0.6},
                            {0.9, 1, 1, 1, 0.95}};
    vl_tf_point stepped[] = {{0.3, 0, 0, 0, 0},
                             {0.45, 1, 0.2, 0, 0.3},
                             {0.45, 0, 0.5, 1, 0.02},
                             {0.6, 0.5, 1, 0.3, 0.2},
                             {0.75, 1, 1, 0, 1}};
    struct {
        const vl_tf_point *p;
        int n;
        double unit, tol;
    } cases[] = {
        /* smooth rho: brute-force error O(h^2), h = 5e-6 voxel: 1e-8 is generous */
        {smooth, 5, 1.0, 1e-8},
        {smooth, 5, 0.25, 1e-8},
        /* dense: opacity 0.95 per 0.05 voxel is rho = 60 per voxel */
        {smooth, 5, 0.05, 1e-8},
        /* a step: the brute force is off by up to h * jump(rho) * T per crossing; an
         * opacity-1 end: its midpoint rule misses about 0.3 h of optical depth */
        {stepped, 5, 1.0, 2e-6},
        {stepped, 5, 3.0, 2e-6},
    };
    double worst_all = 0;
    unsigned seed = 12345;
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        tf_set(&s, cases[c].n, cases[c].p, cases[c].unit);
        vl_reference *r = make_ref(&s, &v, 0);
        double worst = 0;
        for (int ray = 0; ray < 6; ray++) {
            double o[3], d[3], len = 0, t0, t1;
            for (int a = 0; a < 3; a++) {
                seed = seed * 1103515245u + 12345u;
                o[a] = v.dims[a] * 0.5 + ((seed >> 8) % 1000) / 1000.0 - 0.5;
                seed = seed * 1103515245u + 12345u;
                d[a] = ((seed >> 8) % 2000) / 1000.0 - 1.0;
                len += d[a] * d[a];
            }
            for (int a = 0; a < 3; a++)
                d[a] /= sqrt(len);
            const vl_camera *cam = vl_reference_camera(r);
            if (!vl_box_clip(cam->box, o, d, -HUGE_VAL, &t0, &t1))
                continue;
            double got[3], want[3];
            vl_reference_ray(r, o, d, -HUGE_VAL, got, NULL, NULL);
            brute_ray(&v, &s.transfer, o, d, t0, t1, 4000000, want);
            for (int k = 0; k < 3; k++) {
                double e = fabs(got[k] - want[k]);
                if (e > worst)
                    worst = e;
            }
        }
        printf("brute force, case %zu: max difference %.3g (tolerance %g)\n", c, worst,
               cases[c].tol);
        CHECK(worst <= cases[c].tol, "case %zu: %g", c, worst);
        if (worst > worst_all)
            worst_all = worst;
        vl_reference_destroy(r);
    }
    free(v.data);
}

/* An opacity climbing to 1: the ray stops there with that colour; nothing behind counts. */
static double field_zramp(int x, int y, int z, void *ctx)
{
    (void)x, (void)y, (void)ctx;
    return z;
}

static void test_opaque(void)
{
    vl_raw_volume v = make_volume(4, 4, 16, 1, 1, 1, VL_F32, field_zramp, NULL);
    vl_scene s;
    scene_basic(&s, 4, 4);
    s.render.background[0] = s.render.background[1] = s.render.background[2] = 0.5;
    vl_tf_point p[] = {{0, 0.1, 0.2, 0.3, 0},
                       {9, 0.2, 0.4, 0.1, 0.05},
                       {10, 0.9, 0.1, 0.6, 1},
                       {15, 0.3, 0.3, 0.3, 1}};
    tf_set(&s, 4, p, 1.0);
    vl_reference *r = make_ref(&s, &v, 0);
    /* from +z: the entry (value 15, clamped shell) is opaque: colour 0.3 exactly */
    double o[3] = {2, 2, 20}, d[3] = {0, 0, -1}, rgb[3], T;
    vl_reference_ray(r, o, d, -HUGE_VAL, rgb, &T, NULL);
    CHECK(T == 0 && rgb[0] == 0.3 && rgb[1] == 0.3 && rgb[2] == 0.3, "opaque entry: %g %g %g T %g",
          rgb[0], rgb[1], rgb[2], T);
    /* from -z: the opacity reaches 1 at value 10 (z = 10.5); the colour there (0.9, 0.1,
     * 0.6) weighted by what transmittance is left, against the brute force */
    double o2[3] = {2, 2, -5}, d2[3] = {0, 0, 1}, want[3];
    vl_reference_ray(r, o2, d2, -HUGE_VAL, rgb, &T, NULL);
    CHECK(T == 0, "transmittance after an opacity-1 point: %g", T);
    brute_ray(&v, &s.transfer, o2, d2, 5, 21, 8000000, want);
    for (int k = 0; k < 3; k++)
        CHECK(fabs(rgb[k] - want[k]) <= 2e-6, "ramp to opacity 1, channel %d: %.9g vs %.9g", k,
              rgb[k], want[k]);
    printf("opacity-1 ramp: %.9f %.9f %.9f (brute force %.9f %.9f %.9f)\n", rgb[0], rgb[1], rgb[2],
           want[0], want[1], want[2]);
    vl_reference_destroy(r);
    free(v.data);
}

/* Nearest: values are constant per cell, so layers of any transfer function are exact. */
static void test_nearest(void)
{
    int split = 5;
    vl_raw_volume v = make_volume(12, 12, 12, 1, 1, 2, VL_U8, field_layers, &split);
    vl_scene s;
    scene_basic(&s, 8, 8);
    s.render.interpolation = VL_NEAREST;
    vl_tf_point p[2] = {{0, 1, 0, 0, 0.2}, {1, 0, 0, 1, 0.6}};
    tf_set(&s, 2, p, 2.0);
    vl_reference *r = make_ref(&s, &v, 0);
    for (int tilt = 0; tilt < 3; tilt++) {
        double th = tilt * 10.0 * TEST_PI / 180.0;
        double o[3] = {6 - 30 * sin(th), 6, 12 + 30 * cos(th)}, d[3] = {sin(th), 0, -cos(th)};
        double rgb[3], LB = 14.0 / cos(th), LA = 10.0 / cos(th); /* z 10..24 and 0..10 */
        vl_reference_ray(r, o, d, -HUGE_VAL, rgb, NULL, NULL);
        double TB = pow(0.4, LB / 2);
        double want[3] = {TB * emission(1, 0.2, LA, 2), 0, emission(1, 0.6, LB, 2)};
        for (int k = 0; k < 3; k++)
            CHECK(fabs(rgb[k] - want[k]) <= 1e-12, "nearest layers tilt %d ch %d: %.15g vs %.15g",
                  tilt, k, rgb[k], want[k]);
    }
    vl_reference_destroy(r);
    free(v.data);
}

/* ---- convergence and threads ---------------------------------------------------- */

static double field_ml(int x, int y, int z, void *ctx)
{
    (void)ctx; /* Marschner-Lobb on 41^3, [-1, 1]^3, values 0..1 */
    double X = -1 + 2.0 * x / 40, Y = -1 + 2.0 * y / 40, Z = -1 + 2.0 * z / 40;
    double rr = cos(2 * TEST_PI * 6 * cos(TEST_PI * sqrt(X * X + Y * Y) / 2));
    return 255.0 * (1 - sin(TEST_PI * Z / 2) + 0.25 * (1 + rr)) / (2 * 1.25);
}

static double max_diff(const float *a, const float *b, size_t n)
{
    double m = 0;
    for (size_t i = 0; i < n; i++)
        if (fabs((double)a[i] - b[i]) > m)
            m = fabs((double)a[i] - b[i]);
    return m;
}

static void ml_scene(vl_scene *s, uint32_t w, uint32_t h)
{
    scene_basic(s, w, h);
    s->camera.projection = VL_PERSPECTIVE;
    s->camera.azimuth_deg = 30;
    s->camera.elevation_deg = 20;
    s->render.background[2] = 0.25;
    /* ramps, a kink, a step and high opacity, per 2 voxels */
    static const vl_tf_point p[] = {{60, 0, 0, 0, 0},
                                    {100, 1, 0.3, 0, 0.2},
                                    {140, 0.2, 1, 0.2, 0.05},
                                    {140, 0.2, 0.2, 1, 0.5},
                                    {200, 1, 1, 1, 0.98}};
    tf_set(s, 5, p, 2.0);
}

static double render_diff(const vl_scene *s, const vl_raw_volume *v, double h1, double h2,
                          double *ms1)
{
    size_t n = (size_t)s->render.width * s->render.height * 3;
    float *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b);
    vl_reference_opts o;
    vl_reference_opts_defaults(&o);
    o.substep_vox = h1;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    CHECK(vl_reference_render(s, v, &o, a) == 0, "render");
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (ms1)
        *ms1 = (t1.tv_sec - t0.tv_sec) * 1e3 + (t1.tv_nsec - t0.tv_nsec) / 1e6;
    o.substep_vox = h2;
    CHECK(vl_reference_render(s, v, &o, b) == 0, "render");
    double d = max_diff(a, b, n);
    free(a);
    free(b);
    return d;
}

/* The same in double precision, pixel by pixel (the float image hides changes < 6e-8). */
static double pixel_diff(const vl_scene *s, const vl_raw_volume *v, double h1, double h2)
{
    vl_reference *a = make_ref(s, v, h1), *b = make_ref(s, v, h2);
    double m = 0;
    for (uint32_t y = 0; y < s->render.height; y++)
        for (uint32_t x = 0; x < s->render.width; x++) {
            double ca[3], cb[3];
            vl_reference_pixel(a, x, y, ca, NULL);
            vl_reference_pixel(b, x, y, cb, NULL);
            for (int k = 0; k < 3; k++)
                if (fabs(ca[k] - cb[k]) > m)
                    m = fabs(ca[k] - cb[k]);
        }
    vl_reference_destroy(a);
    vl_reference_destroy(b);
    return m;
}

/* Halving the substep must change the image by less than 1e-5 (the accuracy budget of a
 * ground truth for 8-bit and 16-bit error figures); we print the whole ladder. */
static void test_convergence(void)
{
    vl_raw_volume v = make_volume(41, 41, 41, 1, 1, 1, VL_U8, field_ml, NULL);
    vl_scene s;
    ml_scene(&s, 64, 64);
    for (int trilinear = 1; trilinear >= 0; trilinear--) {
        s.render.interpolation = trilinear ? VL_TRILINEAR : VL_NEAREST;
        for (double h = 2.0; h >= VL_REFERENCE_SUBSTEP_VOX / 2; h /= 2) {
            double ms, d = render_diff(&s, &v, h, h / 2, &ms);
            double dd = pixel_diff(&s, &v, h, h / 2);
            printf("%s, substep %g -> %g voxel: max change %.3g in the float image, %.3g in "
                   "double (%.0f ms)\n",
                   trilinear ? "trilinear" : "nearest", h, h / 2, d, dd, ms);
            if (h <= VL_REFERENCE_SUBSTEP_VOX)
                CHECK(dd < 1e-7, "substep %g: halving changes a pixel by %g", h, dd);
            if (h <= VL_REFERENCE_SUBSTEP_VOX)
                CHECK(d < 1e-5, "substep %g: halving changes the image by %g", h, d);
        }
    }
    free(v.data);
}

static void test_threads(void)
{
    vl_raw_volume v = make_volume(41, 41, 41, 1, 1, 1, VL_U8, field_ml, NULL);
    vl_scene s;
    ml_scene(&s, 48, 40);
    size_t n = 48 * 40 * 3;
    float *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b);
    vl_reference_opts o;
    vl_reference_opts_defaults(&o);
    o.threads = 1;
    CHECK(vl_reference_render(&s, &v, &o, a) == 0, "render");
    o.threads = 3;
    CHECK(vl_reference_render(&s, &v, &o, b) == 0, "render");
    CHECK(memcmp(a, b, n * sizeof *a) == 0, "1 and 3 threads differ");
    /* and the image agrees with single pixels */
    vl_reference *r = make_ref(&s, &v, 0);
    for (uint32_t y = 0; y < 40; y += 7)
        for (uint32_t x = 0; x < 48; x += 5) {
            double rgb[3];
            vl_reference_pixel(r, x, y, rgb, NULL);
            for (int k = 0; k < 3; k++)
                CHECK((float)rgb[k] == a[3 * (y * 48 + x) + k], "pixel %u,%u", x, y);
        }
    vl_reference_destroy(r);
    free(a);
    free(b);
    free(v.data);
}

static void test_errors(void)
{
    double value = 1;
    vl_raw_volume v = make_volume(2, 2, 2, 1, 1, 1, VL_U8, field_const, &value);
    vl_scene s;
    scene_basic(&s, 4, 4);
    vl_reference *r;
    vl_reference_opts o;
    vl_reference_opts_defaults(&o);
    s.transfer.unit_vox = 0;
    CHECK(vl_reference_create(&r, &s, &v, &o) == VL_ERR_ARG, "unit 0 accepted");
    s.transfer.unit_vox = 1;
    vl_tf_point p[2] = {{5, 0, 0, 0, 0}, {4, 0, 0, 0, 0}};
    tf_set(&s, 2, p, 1);
    CHECK(vl_reference_create(&r, &s, &v, &o) == VL_ERR_ARG, "unsorted points accepted");
    s.transfer.n_points = 0;
    o.substep_vox = -1;
    CHECK(vl_reference_create(&r, &s, &v, &o) == VL_ERR_ARG, "negative substep accepted");
    o.substep_vox = 0.5;
    s.render.width = 0;
    CHECK(vl_reference_create(&r, &s, &v, &o) == VL_ERR_ARG, "width 0 accepted");
    free(v.data);
}

/* Not a test: `test_reference bench RAW` renders headsq (64x64x93 uint16, spacing
 * 3.2 3.2 1.5) at 256x256 and reports time and the halving change. */
static int bench(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        perror(path);
        return 1;
    }
    vl_raw_volume v;
    memset(&v, 0, sizeof v);
    v.dims[0] = 64, v.dims[1] = 64, v.dims[2] = 93;
    v.spacing[0] = 3.2, v.spacing[1] = 3.2, v.spacing[2] = 1.5;
    v.type = VL_U16;
    size_t n = 64 * 64 * 93;
    v.data = malloc(n * 2);
    size_t got = fread(v.data, 2, n, f);
    fclose(f);
    if (got != n)
        return 1;
    vl_scene s;
    scene_basic(&s, 256, 256);
    vl_tf_point p[] = {{500, 0, 0, 0, 0},
                       {900, 0.9, 0.6, 0.4, 0.08},
                       {1100, 0.9, 0.5, 0.4, 0.02},
                       {1300, 1, 1, 1, 0.3},
                       {3926, 1, 1, 1, 0.9}};
    tf_set(&s, 5, p, 1.0);
    for (int persp = 0; persp < 2; persp++) {
        s.camera.projection = persp ? VL_PERSPECTIVE : VL_ORTHOGRAPHIC;
        s.camera.azimuth_deg = persp ? 40 : 0;
        s.camera.elevation_deg = persp ? -20 : 90;
        double ms,
            d = render_diff(&s, &v, VL_REFERENCE_SUBSTEP_VOX, VL_REFERENCE_SUBSTEP_VOX / 2, &ms);
        printf("headsq 256x256 %s: %.0f ms at substep %g; halving changes it by %.3g "
               "(float image), %.3g (double)\n",
               persp ? "perspective" : "orthographic", ms, VL_REFERENCE_SUBSTEP_VOX, d,
               pixel_diff(&s, &v, VL_REFERENCE_SUBSTEP_VOX, VL_REFERENCE_SUBSTEP_VOX / 2));
        d = render_diff(&s, &v, 2 * VL_REFERENCE_SUBSTEP_VOX, VL_REFERENCE_SUBSTEP_VOX, &ms);
        printf("  substep %g -> %g: %.3g (float), %.3g (double) (%.0f ms at %g)\n",
               2 * VL_REFERENCE_SUBSTEP_VOX, VL_REFERENCE_SUBSTEP_VOX, d,
               pixel_diff(&s, &v, 2 * VL_REFERENCE_SUBSTEP_VOX, VL_REFERENCE_SUBSTEP_VOX), ms,
               2 * VL_REFERENCE_SUBSTEP_VOX);
    }
    free(v.data);
    return failures != 0;
}

int main(int argc, char **argv)
{
    static const struct {
        const char *name;
        void (*fn)(void);
    } tests[] = {
        {"homogeneous", test_homogeneous}, {"diagonal", test_diagonal},
        {"inside", test_inside},           {"background", test_background},
        {"layers", test_layers},           {"brute", test_brute},
        {"opaque", test_opaque},           {"nearest", test_nearest},
        {"convergence", test_convergence}, {"threads", test_threads},
        {"errors", test_errors},
    };
    if (argc == 3 && !strcmp(argv[1], "bench"))
        return bench(argv[2]);
    int ran = 0;
    for (size_t i = 0; i < sizeof tests / sizeof tests[0]; i++)
        if (argc < 2 || !strcmp(argv[1], tests[i].name)) {
            tests[i].fn();
            ran++;
        }
    if (!ran) {
        fprintf(stderr, "unknown test '%s'\n", argv[1]);
        return 2;
    }
    if (failures)
        fprintf(stderr, "%d check(s) failed\n", failures);
    return failures != 0;
}
