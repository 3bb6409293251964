/* The effects in the fixed-point core: gradient shading and single scattering, against
 * closed forms and against themselves (slice updates, backends). */
#include <stdlib.h>
#include <string.h>
#include "core_check.h"
#include "effects.h"
#include "render.h"
#include "scene.h"
#include "volume.h"

#define W 32
#define H 32

/* made on x86-64 by test_core_effects --print (see test_hashes) */
#define HASH_SHADE 0xf14f333b3aba1799ull
#define HASH_SHADE_GOP 0x3c83549a43508ed0ull
#define HASH_SCATTER 0x45209129062f083aull
#define HASH_BOTH 0xc25e2503b306169full

static float image[W * H * 3], other[W * H * 3];

static vl_volume *make_volume(const uint32_t dims[3], const uint8_t *data)
{
    vl_volume *v = NULL;
    const double spacing[3] = {1, 1, 1};
    if (vl_volume_create(&v, dims, spacing, vl_value_map_for_range(VL_U8, 0, 255)))
        return NULL;
    vl_volume_put_all(v, data, VL_U8);
    return v;
}

static void render(vl_volume *v, const vl_scene *s, float *out)
{
    vl_renderer *r = NULL;
    CHECK(vl_renderer_create(&r, v, W, H) == 0);
    render_frame(r, s, out);
    vl_renderer_destroy(r);
}

/* A scene of constant colour c and opacity a per voxel over every value. */
static void scene_for(vl_scene *s, double c, double a)
{
    vl_scene_defaults(s);
    s->render.width = W;
    s->render.height = H;
    s->render.termination = 0;
    s->transfer.n_points = 2;
    s->transfer.points[0] = (vl_tf_point){0, c, c, c, a};
    s->transfer.points[1] = (vl_tf_point){255, c, c, c, a};
}

static double worst_difference(const float *a, const float *b)
{
    double worst = 0;
    for (size_t i = 0; i < W * H * 3; i++)
        worst = fabs(a[i] - b[i]) > worst ? fabs(a[i] - b[i]) : worst;
    return worst;
}

/*
 * A ramp along z seen along z with the headlight: every normal is -z or +z (x and y
 * differences vanish, the padding replicating the edges). Rising towards the eye, the
 * outward normal faces away from the light: ambient only, c' = c ka. Falling, it faces
 * the light and the eye: c' = c (ka + kd) + ks. Either picture is the emission-absorption
 * one of colour c'. Tolerance 2e-6: the shaded sample rounds twice where the table
 * rounds once (one more Q30 LSB, 9.3e-10, per sample; 128 samples along the ray).
 */
static void test_ramp_shading(void)
{
    const uint32_t dims[3] = {8, 8, 16};
    static uint8_t up[8 * 8 * 16], down[8 * 8 * 16];
    for (uint32_t z = 0; z < 16; z++) {
        memset(up + z * 64, (int)(20 + 10 * z), 64);
        memset(down + z * 64, (int)(170 - 10 * z), 64);
    }
    const double c = 0.5, a = 0.05;
    for (int interp = 0; interp < 2; interp++)
        for (int dir = 0; dir < 2; dir++) {
            vl_volume *v = make_volume(dims, dir ? down : up);
            vl_scene s;
            scene_for(&s, c, a);
            s.render.interpolation = interp ? VL_NEAREST : VL_TRILINEAR;
            s.effects.shading = 1;
            render(v, &s, image);
            const vl_scene_effects *e = &s.effects;
            double lit = dir ? c * (e->ambient + e->diffuse) + e->specular : c * e->ambient;
            scene_for(&s, lit, a);
            s.render.interpolation = interp ? VL_NEAREST : VL_TRILINEAR;
            render(v, &s, other);
            CHECK(other[(H / 2 * W + W / 2) * 3] > 0.1 * lit);
            CHECK_NEAR(worst_difference(image, other), 0, 2e-6);
            vl_volume_destroy(v);
        }
}

/* A constant volume has no gradient anywhere: no division blows up, diffuse and specular
 * vanish whatever the light, ambient stays (c' = c ka, tolerance as above); with
 * gradient opacity nothing is left to see (exactly the background). */
static void test_zero_gradient(void)
{
    const uint32_t dims[3] = {8, 8, 8};
    static uint8_t data[512];
    memset(data, 90, sizeof data);
    vl_volume *v = make_volume(dims, data);
    vl_scene s;
    scene_for(&s, 0.8, 0.1);
    s.effects.shading = 1;
    s.effects.light_direction[0] = 1;
    s.effects.light_direction[1] = -2;
    render(v, &s, image);
    scene_for(&s, 0.8 * s.effects.ambient, 0.1);
    render(v, &s, other);
    CHECK_NEAR(worst_difference(image, other), 0, 2e-6);
    scene_for(&s, 0.8, 0.1);
    s.effects.shading = s.effects.gradient_opacity = 1;
    s.render.background[1] = 0.25;
    render(v, &s, image);
    for (size_t i = 0; i < W * H * 3; i++)
        CHECK(image[i] == (i % 3 == 1 ? (float)0.25 : 0));
    vl_volume_destroy(v);
}

/*
 * A sphere with a linear ramp, v = 60000 - 3000 r (16-bit, so that the data's rounding
 * adds below 0.02 degrees): the outward normal is r / |r| everywhere.
 * Central differences of r at distance r err by about 1 / (6 r^2) rad (the ramp's
 * curvature), the Q7 components by 0.5 / 127 each (0.4 degrees): 2 degrees from r = 3 on.
 */
static void test_sphere_gradient(void)
{
    const uint32_t dims[3] = {32, 32, 32};
    static uint16_t data[32 * 32 * 32];
    for (uint32_t z = 0; z < 32; z++)
        for (uint32_t y = 0; y < 32; y++)
            for (uint32_t x = 0; x < 32; x++) {
                double r = sqrt((x - 15.5) * (x - 15.5) + (y - 15.5) * (y - 15.5) +
                                (z - 15.5) * (z - 15.5));
                data[(z * 32 + y) * 32 + x] = (uint16_t)(60000 - 3000 * r + 0.5);
            }
    vl_volume *v = NULL;
    const double spacing[3] = {1, 1, 1};
    CHECK(vl_volume_create(&v, dims, spacing, vl_value_map_for_range(VL_U16, 0, 65535)) == 0);
    vl_volume_put_all(v, data, VL_U16);
    vl_gradient g;
    CHECK(vl_gradient_init(&g, v) == 0);
    CHECK(vl_gradient_sync(&g, v, 8) == 32);
    vl_voxels vox = vl_volume_voxels(v);
    double worst = 0;
    for (uint32_t z = 0; z < 32; z++)
        for (uint32_t y = 0; y < 32; y++)
            for (uint32_t x = 0; x < 32; x++) {
                double d[3] = {x - 15.5, y - 15.5, z - 15.5};
                double r = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                if (r < 3 || r > 14)
                    continue;
                uint32_t w = g.normal[(x + 1) + (y + 1) * vox.stride_y + (z + 1) * vox.stride_z];
                double n[3] = {(int8_t)(w & 0xff), (int8_t)(w >> 8 & 0xff),
                               (int8_t)(w >> 16 & 0xff)};
                double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                double cosine = (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / (len * r);
                double angle = acos(cosine > 1 ? 1 : cosine) * 180 / 3.14159265358979;
                worst = angle > worst ? angle : worst;
            }
    printf("sphere: worst normal %.3g degrees off\n", worst);
    CHECK(worst < 2);
    vl_gradient_free(&g);
    vl_volume_destroy(v);
}

/* Some deterministic lumpy data: triangle waves and a little noise, integer only (the
 * library's sine may differ by an ulp between architectures, the data must not). */
static int32_t tri(uint32_t a)
{
    int32_t m = (int32_t)(a % 64) - 32;
    return m < 0 ? -m : m;
}

static void lumpy(uint8_t *data, const uint32_t dims[3], uint32_t seed)
{
    for (uint32_t z = 0, i = 0; z < dims[2]; z++)
        for (uint32_t y = 0; y < dims[1]; y++)
            for (uint32_t x = 0; x < dims[0]; x++, i++) {
                seed = seed * 1103515245u + 12345u;
                int32_t r = tri(3 * x + y) + tri(2 * y + 3 * z) + tri(x + 4 * z) / 2;
                data[i] = (uint8_t)(70 + 2 * r + (int32_t)(seed >> 28));
            }
}

/* A slice written after the field was built: the slab around it recomputed gives the
 * field built from scratch, word for word (and only those 3 slices are recomputed). */
static void test_gradient_slices(void)
{
    const uint32_t dims[3] = {12, 10, 14};
    static uint8_t data[12 * 10 * 14], slice[120];
    lumpy(data, dims, 1);
    vl_volume *v = make_volume(dims, data);
    vl_gradient g, fresh;
    CHECK(vl_gradient_init(&g, v) == 0 && vl_gradient_init(&fresh, v) == 0);
    vl_gradient_sync(&g, v, 6);
    CHECK(vl_gradient_sync(&g, v, 6) == 0);
    memset(slice, 200, sizeof slice);
    vl_volume_put_slice(v, 6, slice, VL_U8, 1);
    CHECK(vl_gradient_sync(&g, v, 6) == 3);
    vl_gradient_sync(&fresh, v, 6);
    CHECK(!memcmp(g.normal, fresh.normal, g.words * sizeof *g.normal));
    vl_gradient_free(&g);
    vl_gradient_free(&fresh);
    vl_volume_destroy(v);
}

/* The same for the light volume: the part downstream of a written slice, recomputed,
 * is the volume swept from scratch, for lights along and across z, either way. */
static void test_light_slices(void)
{
    const uint32_t dims[3] = {12, 10, 14};
    static uint8_t data[12 * 10 * 14], slice[120];
    const double dirs[][3] = {
        {0, 0, 1}, {0, 0, -1}, {0.6, 0, 0.8}, {0.8, 0.36, -0.48}, {-0.8, 0.6, 0}};
    vl_scene s;
    scene_for(&s, 1, 0.2);
    vl_tf_table *tf = calloc(1, sizeof *tf);
    vl_tf_table_build(tf, &s.transfer, vl_value_map_for_range(VL_U8, 0, 255), 1, VL_TF_STEP30);
    for (uint32_t grid = 1; grid <= 2; grid++)
        for (size_t d = 0; d < sizeof dirs / sizeof *dirs; d++) {
            lumpy(data, dims, 7);
            vl_volume *v = make_volume(dims, data);
            vl_light l, fresh;
            CHECK(vl_light_init(&l, v) == 0 && vl_light_init(&fresh, v) == 0);
            CHECK(vl_light_reserve(&l, v, grid) == 0 && vl_light_reserve(&fresh, v, grid) == 0);
            CHECK(vl_light_sync(&l, v, 1, tf, dirs[d], 0) == 14);
            memset(slice, 250, sizeof slice);
            vl_volume_put_slice(v, 5, slice, VL_U8, 1);
            CHECK(vl_light_sync(&l, v, 1, tf, dirs[d], 0) == 1);
            vl_light_sync(&fresh, v, 1, tf, dirs[d], 1);
            CHECK(!memcmp(l.t_q15, fresh.t_q15, l.cells * sizeof *l.t_q15));
            vl_light_free(&l);
            vl_light_free(&fresh);
            vl_volume_destroy(v);
        }
    free(tf);
}

/*
 * Scattering of the headlight in a homogeneous box of depth L seen along z, no emission:
 * B = albedo p(-1) E (1 - exp(-2 sigma L)) / 2 (the closed form of the slab).
 * The light volume holds T_L at cell centres and a sample takes its nearest cell's:
 * T_L is off by exp(+-sigma / 2) at most there, symmetric around each centre, so B is
 * off by well below sigma / 2 relative; the light's entry half step and the Q15 cells
 * add below 1e-4. Tolerance: sigma / 4 relative (1.3 % at the opacity 0.1 per voxel).
 */
static void test_light_slab(void)
{
    const uint32_t dims[3] = {8, 8, 20};
    static uint8_t data[8 * 8 * 20];
    memset(data, 100, sizeof data);
    vl_volume *v = make_volume(dims, data);
    const double a = 0.1, sigma = -log(1 - a), g[2] = {0, 0.5};
    for (int k = 0; k < 2; k++) {
        vl_scene s;
        scene_for(&s, 0, a);
        s.effects.scattering = 1;
        s.effects.light_grid = 1;
        s.effects.anisotropy = g[k];
        s.effects.light_color[0] = 2;
        render(v, &s, image);
        double p = vl_phase_hg(g[k], -1), b = s.effects.albedo * p * (1 - exp(-2 * sigma * 20)) / 2;
        double got = image[(H / 2 * W + W / 2) * 3 + 1];
        CHECK_NEAR(got, b, b * sigma / 4);
        CHECK_NEAR(image[(H / 2 * W + W / 2) * 3], 2 * got, 2e-6); /* E: 2 against 1 */
    }
    vl_volume_destroy(v);
}

/* A light behind an opaque wall: the fog in front of the wall gets no light and the
 * wall's front none either, so the picture is exactly black; lit from the front, not. */
static void test_light_wall(void)
{
    const uint32_t dims[3] = {8, 8, 16};
    static uint8_t data[8 * 8 * 16];
    for (uint32_t z = 0; z < 16; z++)
        memset(data + z * 64, z < 4 ? 250 : 100, 64);
    vl_volume *v = make_volume(dims, data);
    vl_scene s;
    scene_for(&s, 0, 0.05);
    s.transfer.points[1] = (vl_tf_point){250, 0, 0, 0, 1};
    s.transfer.points[0].value = 150; /* below 150: the fog, 0.05; 250: opaque */
    s.effects.scattering = 1;
    s.effects.light_grid = 1;
    s.effects.light_direction[2] = 1; /* from behind the wall towards the eye */
    render(v, &s, image);
    for (size_t i = 0; i < W * H * 3; i++)
        CHECK(image[i] == 0);
    s.effects.light_direction[2] = -1;
    render(v, &s, image);
    CHECK(image[(H / 2 * W + W / 2) * 3] > 0.01);
    vl_volume_destroy(v);
}

/* Every backend (render.simd 0, 1, AVX2's 2) gives the same bits with the effects on. */
static void test_backends(void)
{
    const uint32_t dims[3] = {24, 20, 28};
    static uint8_t data[24 * 20 * 28];
    lumpy(data, dims, 3);
    vl_volume *v = make_volume(dims, data);
    for (int fx = 1; fx < 8; fx++) {
        vl_scene s;
        scene_for(&s, 0.7, 0.08);
        s.transfer.points[0] = (vl_tf_point){80, 0.2, 0.5, 0.9, 0};
        s.camera.azimuth_deg = 30;
        s.camera.elevation_deg = 20;
        s.effects.shading = fx & 1;
        s.effects.gradient_opacity = fx & 1 && fx & 4;
        s.effects.scattering = !!(fx & 2);
        s.effects.light_direction[0] = 0.5;
        s.effects.anisotropy = 0.3;
        s.render.simd = 0;
        render(v, &s, image);
        for (int simd = 1; simd <= 2; simd++) {
            s.render.simd = simd;
            render(v, &s, other);
            CHECK(!memcmp(image, other, sizeof image));
        }
    }
    vl_volume_destroy(v);
}

/* 64-bit FNV-1a of an image's bits. */
static uint64_t fnv1a(const float *img)
{
    const unsigned char *b = (const unsigned char *)img;
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < W * H * 3 * sizeof *img; i++)
        h = (h ^ b[i]) * 0x100000001b3ull;
    return h;
}

/*
 * The images of four effect scenes hash as they did on x86-64 (scalar), where these
 * hashes were made: aarch64 and armhf (this test runs under qemu-user in the cross
 * builds) must give the same bits. After an intended change, `test_core_effects --print`
 * prints the new ones.
 */
static void test_hashes(int print)
{
    static const uint64_t want[4] = {HASH_SHADE, HASH_SHADE_GOP, HASH_SCATTER, HASH_BOTH};
    const uint32_t dims[3] = {24, 20, 28};
    static uint8_t data[24 * 20 * 28];
    lumpy(data, dims, 11);
    vl_volume *v = make_volume(dims, data);
    for (int k = 0; k < 4; k++) {
        vl_scene s;
        scene_for(&s, 0.6, 0.07);
        s.transfer.points[0] = (vl_tf_point){70, 0.9, 0.4, 0.1, 0};
        s.camera.azimuth_deg = -40;
        s.camera.elevation_deg = 25;
        s.effects.shading = k != 2;
        s.effects.gradient_opacity = k == 1;
        s.effects.scattering = k >= 2;
        s.effects.light_direction[1] = -0.7;
        s.effects.anisotropy = -0.2;
        s.effects.light_grid = k == 3 ? 4 : 2;
        s.render.simd = 0;
        render(v, &s, image);
        if (print)
            printf("hash %d: 0x%016llxull\n", k, (unsigned long long)fnv1a(image));
        else
            CHECK(fnv1a(image) == want[k]);
    }
    vl_volume_destroy(v);
}

/* The loop for exactly the effects asked for; refusals name the key. */
static void test_plan(void)
{
    const uint32_t dims[3] = {8, 8, 8};
    static uint8_t data[512];
    lumpy(data, dims, 5);
    vl_volume *v = make_volume(dims, data);
    vl_renderer *r = NULL;
    CHECK(vl_renderer_create(&r, v, W, H) == 0);
    vl_scene s;
    scene_for(&s, 0.5, 0.1);
    CHECK(vl_renderer_refusal(&s) == NULL);
    CHECK(vl_renderer_prepare(r, &s) == 0);
    vl_renderer_plan p = vl_renderer_get_plan(r);
    CHECK(strstr(p.loop, "_q30") && p.gradient_slices == 0 && p.light_slices == 0);
    s.effects.shading = 1;
    CHECK(vl_renderer_prepare(r, &s) == 0);
    p = vl_renderer_get_plan(r);
    CHECK(strstr(p.loop, "_tri_shade") && !strstr(p.loop, "scatter") && p.gradient_slices == 8);
    CHECK(vl_renderer_prepare(r, &s) == 0 && vl_renderer_get_plan(r).gradient_slices == 0);
    s.effects.scattering = 1;
    CHECK(vl_renderer_prepare(r, &s) == 0);
    p = vl_renderer_get_plan(r);
    CHECK(strstr(p.loop, "_tri_shadescatter") && p.light_slices == 8);
    CHECK(p.light_cells[0] == 4); /* the default grid, 2 */
    s.render.algorithm = VL_SHELLS;
    CHECK(strstr(vl_renderer_refusal(&s), "render.algorithm = raycast") != NULL);
    CHECK(vl_renderer_prepare(r, &s) != 0);
    s.render.algorithm = VL_RAYCAST;
    s.camera.projection = VL_PERSPECTIVE;
    CHECK(strstr(vl_renderer_refusal(&s), "camera.projection") != NULL);
    vl_renderer_destroy(r);
    vl_volume_destroy(v);
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--print")) {
        test_hashes(1);
        return 0;
    }
    test_ramp_shading();
    test_zero_gradient();
    test_sphere_gradient();
    test_gradient_slices();
    test_light_slices();
    test_light_slab();
    test_light_wall();
    test_backends();
    test_plan();
    test_hashes(0);
    TEST_DONE();
}
