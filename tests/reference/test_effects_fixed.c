/* The fixed-point renderer's effects against the reference on the analytic scenes: the
 * lit slab, a slab lit at an angle, the light behind a wall, a shaded ramp. Every pixel
 * within 1/255 (the goal the effects are held to on analytic scenes), with the worst
 * error printed. `test_effects_fixed NAME`. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "reference.h"
#include "render.h"
#include "volume.h"
#include "vl_error.h"

#define W 24
#define H 24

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

static uint8_t voxels[64 * 64 * 32];

/* A u8 volume: value f(x, y, z). */
static vl_raw_volume make_raw(const uint32_t n[3], uint8_t (*f)(uint32_t, uint32_t, uint32_t))
{
    vl_raw_volume v;
    memset(&v, 0, sizeof v);
    memcpy(v.dims, n, sizeof v.dims);
    v.spacing[0] = v.spacing[1] = v.spacing[2] = 1;
    v.type = VL_U8;
    v.data = voxels;
    v.data_min = 255;
    v.data_max = 0;
    for (uint32_t z = 0; z < n[2]; z++)
        for (uint32_t y = 0; y < n[1]; y++)
            for (uint32_t x = 0; x < n[0]; x++) {
                uint8_t b = f(x, y, z);
                voxels[x + n[0] * (y + n[1] * z)] = b;
                v.data_min = b < v.data_min ? b : v.data_min;
                v.data_max = b > v.data_max ? b : v.data_max;
            }
    return v;
}

static uint8_t f_const(uint32_t x, uint32_t y, uint32_t z)
{
    (void)x, (void)y, (void)z;
    return 100;
}

static uint8_t f_wall(uint32_t x, uint32_t y, uint32_t z)
{
    (void)x, (void)y;
    return z < 8 ? 200 : 100;
}

static uint8_t f_ramp(uint32_t x, uint32_t y, uint32_t z)
{
    (void)z;
    return (uint8_t)(60 + 4 * x + 2 * y);
}

/* Worst absolute difference between the fixed-point frame and the reference. */
static double compare(const vl_scene *s, const vl_raw_volume *raw)
{
    static float fixed[W * H * 3], ref[W * H * 3];
    vl_volume *vol = NULL;
    vl_renderer *r = NULL;
    double worst = HUGE_VAL;
    vl_value_map map = vl_value_map_for_range(raw->type, raw->data_min, raw->data_max);
    if (vl_volume_create(&vol, raw->dims, raw->spacing, map))
        return worst;
    vl_volume_put_all(vol, raw->data, raw->type);
    int rc = vl_renderer_create(&r, vol, W, H);
    if (!rc)
        rc = vl_renderer_prepare(r, s);
    CHECK(rc == 0, "the renderer refuses the scene: %s", vl_strerror(rc));
    if (!rc) {
        for (uint32_t t = 0; t < vl_renderer_tile_count(r); t++)
            vl_renderer_render_tile(r, t);
        vl_renderer_read_float(r, fixed);
        rc = vl_reference_render(s, raw, NULL, ref);
        CHECK(rc == 0, "the reference refuses the scene: %s", vl_strerror(rc));
        worst = 0;
        for (size_t i = 0; !rc && i < W * H * 3; i++)
            worst = fabs(fixed[i] - ref[i]) > worst ? fabs(fixed[i] - ref[i]) : worst;
    }
    vl_renderer_destroy(r);
    vl_volume_destroy(vol);
    return worst;
}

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

#define GOAL (1.0 / 255)

static void report(const char *what, double worst)
{
    printf("%s: worst difference from the reference %.3g (%.2f/255)\n", what, worst, worst * 255);
    CHECK(worst <= GOAL, "%s: %.3g is more than 1/255", what, worst);
}

int main(int argc, char **argv)
{
    const char *name = argc > 1 ? argv[1] : "";
    vl_scene s;
    if (!strcmp(name, "slab")) {
        const uint32_t n[3] = {8, 8, 16};
        vl_raw_volume raw = make_raw(n, f_const);
        scene_for(&s, 0.6, 0.05);
        s.effects.scattering = 1;
        s.effects.light_color[0] = 1.5;
        report("headlit slab", compare(&s, &raw));
    } else if (!strcmp(name, "angle")) {
        const uint32_t n[3] = {64, 64, 8};
        vl_raw_volume raw = make_raw(n, f_const);
        for (int deg = 0; deg <= 60; deg += 30) {
            scene_for(&s, 0.3, 0.08);
            s.effects.scattering = 1;
            s.effects.albedo = 0.7;
            s.effects.light_direction[0] = sin(deg * 3.14159265358979 / 180);
            s.effects.light_direction[2] = -cos(deg * 3.14159265358979 / 180);
            s.camera.pixel_size_fit = 0;
            s.camera.pixel_size_vox = 0.5; /* the middle of the slab, away from its sides */
            char what[64];
            snprintf(what, sizeof what, "slab lit at %d degrees", deg);
            report(what, compare(&s, &raw));
        }
    } else if (!strcmp(name, "wall")) {
        const uint32_t n[3] = {8, 8, 24};
        vl_raw_volume raw = make_raw(n, f_wall);
        scene_for(&s, 0.4, 0.05);
        s.transfer.n_points = 3;
        s.transfer.points[1] = (vl_tf_point){100, 0.4, 0.4, 0.4, 0.05};
        s.transfer.points[2] = (vl_tf_point){200, 0.9, 0.9, 0.9, 1};
        s.effects.scattering = 1;
        s.effects.albedo = 1;
        s.effects.light_direction[2] = 1;
        report("light behind a wall", compare(&s, &raw));
    } else if (!strcmp(name, "ramp")) {
        const uint32_t n[3] = {24, 24, 12};
        vl_raw_volume raw = make_raw(n, f_ramp);
        scene_for(&s, 0.7, 0.06);
        s.effects.shading = 1;
        s.effects.light_direction[0] = 1;
        s.effects.light_direction[1] = -1;
        s.camera.pixel_size_fit = 0;
        s.camera.pixel_size_vox = 0.5; /* inside the ramp, away from its clamped sides */
        report("shaded ramp", compare(&s, &raw));
    } else {
        fprintf(stderr, "usage: test_effects_fixed slab|angle|wall|ramp\n");
        return 2;
    }
    return failures ? 1 : 0;
}
