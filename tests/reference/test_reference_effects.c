/* The reference renderer's effects against closed forms: the lit slab, isotropy at g = 0,
 * a light behind an opaque wall, the gradient of a linear ramp and its shaded colour.
 * `test_reference_effects NAME`. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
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

typedef double (*field_fn)(int x, int y, int z, const double *k);

/* A float32 volume of f at the voxel centres (float holds the small integers and ramps
 * used here exactly). */
static vl_raw_volume make_volume(const uint32_t n[3], const double sp[3], field_fn f,
                                 const double *k)
{
    vl_raw_volume v;
    memset(&v, 0, sizeof v);
    memcpy(v.dims, n, sizeof v.dims);
    memcpy(v.spacing, sp, sizeof v.spacing);
    v.type = VL_F32;
    v.data = malloc((size_t)n[0] * n[1] * n[2] * sizeof(float));
    v.data_min = HUGE_VAL;
    v.data_max = -HUGE_VAL;
    for (uint32_t z = 0; z < n[2]; z++)
        for (uint32_t y = 0; y < n[1]; y++)
            for (uint32_t x = 0; x < n[0]; x++) {
                size_t i = x + (size_t)n[0] * (y + (size_t)n[1] * z);
                ((float *)v.data)[i] = (float)f((int)x, (int)y, (int)z, k);
                double s = vl_raw_volume_value(&v, i);
                v.data_min = s < v.data_min ? s : v.data_min;
                v.data_max = s > v.data_max ? s : v.data_max;
            }
    return v;
}

static double field_const(int x, int y, int z, const double *k)
{
    (void)x, (void)y, (void)z;
    return k[0];
}

/* k[0] below slice k[1], k[2] from it on. */
static double field_layers(int x, int y, int z, const double *k)
{
    (void)x, (void)y;
    return z < (int)k[1] ? k[0] : k[2];
}

/* k[0] + k[1] x + k[2] y + k[3] z inside the sphere of radius k[4] about the centre
 * (k[5], k[6], k[7]) in voxel indices, 0 outside. */
static double field_ramp_sphere(int x, int y, int z, const double *k)
{
    double dx = x - k[5], dy = y - k[6], dz = z - k[7];
    if (dx * dx + dy * dy + dz * dz > k[4] * k[4])
        return 0;
    return k[0] + k[1] * x + k[2] * y + k[3] * z;
}

/* Colour c and opacity a (per voxel) for every value. */
static void tf_constant(vl_scene *s, double c, double a)
{
    vl_tf_point p[2] = {{-1e9, c, c, c, a}, {1e9, c, c, c, a}};
    s->transfer.n_points = 2;
    memcpy(s->transfer.points, p, sizeof p);
    s->transfer.unit_vox = 1;
}

static vl_reference *make_ref(const vl_scene *s, const vl_raw_volume *v)
{
    vl_reference *r = NULL;
    int err = vl_reference_create(&r, s, v, NULL);
    CHECK(err == 0, "vl_reference_create: %s", vl_strerror(err));
    return r;
}

/* The ray along the view direction through the box centre (the camera's forward). */
static void centre_ray(const vl_reference *r, double rgb[3], double *t)
{
    const vl_camera *c = vl_reference_camera(r);
    vl_reference_ray(r, c->centre, c->forward, -HUGE_VAL, rgb, t, NULL);
}

static double rho_per_vox(double a)
{
    return -log(1 - a);
}

/*
 * Tolerance of the closed-form comparisons below: the volumes are homogeneous along the
 * ray, so rho is constant and the only approximation is the 4-node Gauss rule applied to
 * the smooth e^(-k sigma s) factors of T_L and T_V over substeps of 0.25 voxel, where
 * sigma h <= 0.1: its relative error is below (sigma h)^8 / 8! ~ 1e-13 per substep. 1e-9
 * leaves room for the rounding of a few hundred substeps and still catches any error in
 * a factor (a wrong phase, a missing T_L, a doubled path) by many orders of magnitude.
 */
#define TOL_CLOSED 1e-9

/* A homogeneous slab of L voxels seen along the axis with the headlight:
 * B = c (1 - e^(-sigma L)) + albedo p(-1) E (1 - e^(-2 sigma L)) / 2. */
static void test_slab(void)
{
    const double c = 0.6, a = 0.05, albedo = 0.5, E[3] = {1.5, 1, 0.25};
    const double gs[3] = {0, 0.3, -0.6};
    const uint32_t n[3] = {8, 8, 16};
    const double sp[3] = {1, 1, 1}, k = 1;
    vl_raw_volume v = make_volume(n, sp, field_const, &k);
    for (int gi = 0; gi < 3; gi++) {
        vl_scene s;
        vl_scene_defaults(&s);
        tf_constant(&s, c, a);
        s.effects.scattering = 1;
        s.effects.albedo = albedo;
        s.effects.anisotropy = gs[gi];
        memcpy(s.effects.light_color, E, sizeof E);
        vl_reference *r = make_ref(&s, &v);
        if (!r)
            break;
        double rgb[3], t, sL = rho_per_vox(a) * n[2];
        centre_ray(r, rgb, &t);
        double g = gs[gi], p = (1 - g * g) / (4 * TEST_PI * pow(1 + g, 3)); /* cos = -1 */
        for (int ch = 0; ch < 3; ch++) {
            double want = c * -expm1(-sL) + albedo * p * E[ch] * -expm1(-2 * sL) / 2;
            CHECK(fabs(rgb[ch] - want) <= TOL_CLOSED, "g %g channel %d: %.15g, closed form %.15g",
                  g, ch, rgb[ch], want);
        }
        CHECK(fabs(t - exp(-sL)) <= TOL_CLOSED, "transmittance %.15g, want %.15g", t, exp(-sL));
        CHECK(fabs(vl_reference_phase(g, -1) - p) <= 1e-15 * p, "phase(-1)");
        vl_reference_destroy(r);
    }
    free(v.data);
}

/* The phase function integrates to 1 over the sphere for any g (midpoint rule in cos
 * over 2e5 intervals: error below 1e-6 even for g = 0.9, whose peak is 1/(4 pi 0.01)). */
static void test_phase(void)
{
    const double gs[] = {-0.9, -0.3, 0, 0.5, 0.9};
    for (size_t i = 0; i < sizeof gs / sizeof gs[0]; i++) {
        const int m = 200000;
        double sum = 0;
        for (int j = 0; j < m; j++)
            sum += vl_reference_phase(gs[i], -1 + (j + 0.5) * 2.0 / m);
        sum *= 2 * TEST_PI * 2.0 / m;
        CHECK(fabs(sum - 1) < 1e-6, "g %g: integral of p over the sphere %.9g", gs[i], sum);
    }
}

/*
 * g = 0: an infinitely wide slab (wide enough that every light path leaves through the
 * front face) lit at angle phi from the view axis. Only the light's path changes, to
 * d / cos phi at depth d, so B = c (1 - e^(-sigma L)) + albedo E (1 - e^(-sigma L (1 +
 * sec phi))) / (4 pi (1 + sec phi)): the phase is 1/(4 pi) at every angle. With g != 0
 * the same formula must fail (the test would catch a phase ignoring the angle).
 */
static void test_isotropic(void)
{
    const double c = 0.3, a = 0.08, albedo = 0.7;
    const uint32_t n[3] = {64, 64, 8};
    const double sp[3] = {1, 1, 1}, k = 1;
    const double angles[] = {0, 20, 45, 60};
    vl_raw_volume v = make_volume(n, sp, field_const, &k);
    for (size_t i = 0; i < sizeof angles / sizeof angles[0]; i++)
        for (int aniso = 0; aniso < 2; aniso++) {
            double phi = angles[i] * TEST_PI / 180;
            vl_scene s;
            vl_scene_defaults(&s);
            tf_constant(&s, c, a);
            s.effects.scattering = 1;
            s.effects.albedo = albedo;
            s.effects.anisotropy = aniso ? 0.5 : 0;
            s.effects.light_direction[0] = sin(phi);
            s.effects.light_direction[2] = -cos(phi);
            vl_reference *r = make_ref(&s, &v);
            if (!r)
                break;
            double rgb[3], t, sL = rho_per_vox(a) * n[2], f = 1 + 1 / cos(phi);
            centre_ray(r, rgb, &t);
            double want = c * -expm1(-sL) + albedo * -expm1(-sL * f) / (4 * TEST_PI * f);
            double err = fabs(rgb[0] - want);
            if (aniso)
                CHECK(angles[i] == 0 || err > 1e-3,
                      "g 0.5 at %g degrees agrees with the isotropic answer (%.3g)", angles[i],
                      err);
            else
                CHECK(err <= TOL_CLOSED, "%g degrees: %.15g, closed form %.15g", angles[i], rgb[0],
                      want);
            vl_reference_destroy(r);
        }
    free(v.data);
}

/*
 * A light behind an opaque wall: the light travels towards the eye (+z) and meets a wall
 * of opacity 1 before the lit medium, so the medium gets no light and the picture is the
 * scattering-free one. Without the wall (the same medium alone) the scattered light is
 * clearly there, so the test can fail.
 */
static void test_wall(void)
{
    const uint32_t n[3] = {8, 8, 24};
    const double sp[3] = {1, 1, 1};
    const double wall[3] = {2, 8, 1}; /* value 2 in slices 0..7, the medium (1) after */
    vl_tf_point p[3] = {{0, 0, 0, 0, 0}, {1, 0.4, 0.4, 0.4, 0.05}, {2, 0.9, 0.9, 0.9, 1}};
    double with[2][3], t;
    for (int on = 0; on < 2; on++) {
        vl_raw_volume v = make_volume(n, sp, field_layers, wall);
        vl_scene s;
        vl_scene_defaults(&s);
        s.transfer.n_points = 3;
        memcpy(s.transfer.points, p, sizeof p);
        s.effects.scattering = on;
        s.effects.albedo = 1;
        s.effects.light_color[0] = s.effects.light_color[1] = s.effects.light_color[2] = 16;
        s.effects.light_direction[2] = 1;
        vl_reference *r = make_ref(&s, &v);
        if (r) {
            centre_ray(r, with[on], &t);
            const vl_camera *c = vl_reference_camera(r);
            double x[3] = {c->centre[0], c->centre[1], 20.5}; /* in the medium */
            CHECK(vl_reference_light(r, x) == 0, "light behind the wall: T_L %g",
                  vl_reference_light(r, x));
            vl_reference_destroy(r);
        }
        free(v.data);
    }
    CHECK(fabs(with[1][0] - with[0][0]) <= TOL_CLOSED, "scattering behind an opaque wall adds %.3g",
          with[1][0] - with[0][0]);

    /* the medium alone, lit from behind, scatters: albedo p(+1 for g 0) E T_L > 0 */
    const uint32_t m[3] = {8, 8, 16};
    const double one = 1;
    vl_raw_volume v = make_volume(m, sp, field_const, &one);
    vl_scene s;
    vl_scene_defaults(&s);
    s.transfer.n_points = 3;
    memcpy(s.transfer.points, p, sizeof p);
    s.effects.scattering = 1;
    s.effects.albedo = 1;
    s.effects.light_direction[2] = 1;
    vl_reference *r = make_ref(&s, &v);
    if (r) {
        double rgb[3], sL = rho_per_vox(0.05) * 16;
        centre_ray(r, rgb, &t);
        /* light and view attenuate along complementary paths: T_L T_V = e^(-sigma L) */
        double want = 0.4 * -expm1(-sL) + sL * exp(-sL) / (4 * TEST_PI);
        CHECK(fabs(rgb[0] - want) <= TOL_CLOSED, "back-lit slab %.15g, closed form %.15g", rgb[0],
              want);
        vl_reference_destroy(r);
    }
    free(v.data);
}

/*
 * A sphere holding a linear ramp f = f0 + a x + b y + c z (voxel indices) on anisotropic
 * voxels: trilinear interpolation reproduces a linear function and central differences
 * differentiate it exactly, so wherever the stencil (one spacing either side, and the 8
 * voxels around each end) stays inside the sphere the gradient is (a/sx, b/sy, c/sz) up
 * to rounding (relative 1e-12 for values of order 1e3). A constant volume has gradient 0.
 */
static void test_gradient(void)
{
    const uint32_t n[3] = {32, 32, 32};
    const double sp[3] = {0.5, 1, 2};
    const double k[8] = {500, 3, -2, 5, 13, 15.5, 15.5, 15.5};
    vl_raw_volume v = make_volume(n, sp, field_ramp_sphere, k);
    vl_scene s;
    vl_scene_defaults(&s);
    tf_constant(&s, 0.5, 0.01);
    s.effects.shading = 1;
    vl_reference *r = make_ref(&s, &v);
    if (r) {
        const double want[3] = {k[1] / sp[0], k[2] / sp[1], k[3] / sp[2]};
        const double inner = k[4] - 2 * sqrt(3.0); /* voxels: stencil and cell inside */
        unsigned seed = 12345, tested = 0;
        for (int i = 0; i < 2000; i++) {
            double u[3], d2 = 0, x[3], g[3];
            for (int a = 0; a < 3; a++) {
                seed = seed * 1103515245u + 12345u;
                u[a] = ((seed >> 8) / 16777216.0 * 2 - 1) * inner;
                d2 += u[a] * u[a];
            }
            if (d2 > inner * inner)
                continue;
            for (int a = 0; a < 3; a++)
                x[a] = (k[5 + a] + u[a] + 0.5) * sp[a]; /* voxel centres at (i + 0.5) sp */
            vl_reference_gradient(r, x, g);
            for (int a = 0; a < 3; a++)
                CHECK(fabs(g[a] - want[a]) <= 1e-12 * 1e3,
                      "gradient[%d] at %g %g %g: %.15g, want %g", a, x[0], x[1], x[2], g[a],
                      want[a]);
            tested++;
        }
        CHECK(tested > 500, "only %u points inside", tested);
        vl_reference_destroy(r);
    }
    free(v.data);

    const double c0 = 7;
    vl_raw_volume flat = make_volume(n, sp, field_const, &c0);
    r = make_ref(&s, &flat);
    if (r) {
        double x[3] = {3.3, 17.1, 40.2}, g[3];
        vl_reference_gradient(r, x, g);
        CHECK(g[0] == 0 && g[1] == 0 && g[2] == 0, "constant field: gradient %g %g %g", g[0], g[1],
              g[2]);
        vl_reference_destroy(r);
    }
    free(flat.data);
}

/*
 * The shaded colour of a ramp in x and y (constant along the view axis z, far from the x
 * and y faces, so every stencil is inside): n = -grad f / |grad f| is the same on the
 * whole ray and c' = c (ka + kd max(0, n.l)) + ks max(0, n.h)^s, B = c' (1 - e^(-sigma
 * L)). A constant volume (gradient 0) gives ambient only, finite.
 */
static void test_shaded(void)
{
    const uint32_t n[3] = {24, 24, 12};
    const double sp[3] = {1, 1, 1};
    const double k[8] = {200, 2, -1, 0, 1e9, 0, 0, 0};
    const double c = 0.7, a = 0.06;
    const double lights[3][3] = {{1, -1, -2}, {-1, 0.5, -1}, {0, 0, -1}};
    vl_raw_volume v = make_volume(n, sp, field_ramp_sphere, k);
    for (int li = 0; li < 3; li++) {
        vl_scene s;
        vl_scene_defaults(&s);
        tf_constant(&s, c, a);
        s.effects.shading = 1;
        s.effects.specular = 0.5;
        s.effects.shininess = 8;
        memcpy(s.effects.light_direction, lights[li], sizeof lights[li]);
        vl_reference *r = make_ref(&s, &v);
        if (!r)
            break;
        const vl_camera *cam = vl_reference_camera(r);
        /* camera frame to volume frame, as the scene documents it */
        double l[3], view[3], h[3], nn[3], len = 0, hl = 0;
        for (int d = 0; d < 3; d++) {
            l[d] = -(lights[li][0] * cam->right[d] + lights[li][1] * cam->up[d] -
                     lights[li][2] * cam->forward[d]);
            len += l[d] * l[d];
        }
        double gl = sqrt(k[1] * k[1] + k[2] * k[2]);
        for (int d = 0; d < 3; d++) {
            l[d] /= sqrt(len);
            view[d] = -cam->forward[d];
            h[d] = l[d] + view[d];
            hl += h[d] * h[d];
            nn[d] = -(d == 0 ? k[1] : d == 1 ? k[2] : 0) / gl;
        }
        double nl = 0, nh = 0;
        for (int d = 0; d < 3; d++) {
            nl += nn[d] * l[d];
            nh += nn[d] * h[d] / sqrt(hl);
        }
        double lit = 0.3 + 0.7 * (nl > 0 ? nl : 0), spec = 0.5 * (nh > 0 ? pow(nh, 8) : 0);
        double rgb[3], t, sL = rho_per_vox(a) * n[2];
        centre_ray(r, rgb, &t);
        double want = (c * lit + spec) * -expm1(-sL);
        CHECK(fabs(rgb[0] - want) <= TOL_CLOSED, "light %d: shaded %.15g, formula %.15g", li,
              rgb[0], want);
        vl_reference_destroy(r);
    }
    free(v.data);

    const double one = 1;
    vl_raw_volume flat = make_volume(n, sp, field_const, &one);
    vl_scene s;
    vl_scene_defaults(&s);
    tf_constant(&s, c, a);
    s.effects.shading = 1;
    vl_reference *r = make_ref(&s, &flat);
    if (r) {
        double rgb[3], t, sL = rho_per_vox(a) * n[2];
        centre_ray(r, rgb, &t);
        double want = c * 0.3 * -expm1(-sL);
        CHECK(isfinite(rgb[0]) && fabs(rgb[0] - want) <= TOL_CLOSED,
              "zero gradient: %.15g, ambient only %.15g", rgb[0], want);
        vl_reference_destroy(r);
    }
    free(flat.data);
}

int main(int argc, char **argv)
{
    static const struct {
        const char *name;
        void (*fn)(void);
    } tests[] = {{"slab", test_slab}, {"phase", test_phase},       {"isotropic", test_isotropic},
                 {"wall", test_wall}, {"gradient", test_gradient}, {"shaded", test_shaded}};
    if (argc != 2) {
        fprintf(stderr, "usage: test_reference_effects NAME\n");
        return 2;
    }
    for (size_t i = 0; i < sizeof tests / sizeof tests[0]; i++)
        if (strcmp(argv[1], tests[i].name) == 0) {
            tests[i].fn();
            if (failures)
                fprintf(stderr, "%s: %d check(s) failed\n", argv[1], failures);
            return failures ? 1 : 0;
        }
    fprintf(stderr, "test_reference_effects: no test '%s'\n", argv[1]);
    return 2;
}
