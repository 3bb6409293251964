/* Fewer rays than pixels (render.ray_density): the pixels that cast a ray keep the bits of
 * a full-density frame, the others are the bilinear blend of the cast pixels around them
 * in their own tile, and auto picks the stride the documentation says. */
#include <stdlib.h>
#include <string.h>
#include "vl_test.h"
#include "render_internal.h"
#include "scene.h"
#include "volume.h"
#include "vl_error.h"

#define W 77
#define H 53

static vl_accum full[W * H];

static vl_volume *make_volume(void)
{
    static const uint32_t dims[3] = {40, 36, 30};
    static uint8_t data[40 * 36 * 30];
    uint32_t seed = 12345;
    for (uint32_t z = 0; z < dims[2]; z++)
        for (uint32_t y = 0; y < dims[1]; y++)
            for (uint32_t x = 0; x < dims[0]; x++) {
                seed = seed * 1664525u + 1013904223u;
                /* a blob plus noise: smooth parts and neighbours that differ a lot */
                int dx = (int)x - 20, dy = (int)y - 18, dz = (int)z - 15;
                int blob = 255 - 3 * (dx * dx + dy * dy + dz * dz) / 4;
                int v = (blob > 0 ? blob : 0) / 2 + (int)(seed >> 26);
                data[x + dims[0] * (y + dims[1] * z)] = (uint8_t)(v > 255 ? 255 : v);
            }
    vl_volume *v = NULL;
    const double spacing[3] = {1, 1, 1};
    if (vl_volume_create(&v, dims, spacing, vl_value_map_for_range(VL_U8, 0, 255)))
        return NULL;
    vl_volume_put_all(v, data, VL_U8);
    return v;
}

static void base_scene(vl_scene *s)
{
    vl_scene_defaults(s);
    s->render.width = W;
    s->render.height = H;
    s->render.step_vox = 0.5;
    s->camera.azimuth_deg = 25;
    s->camera.elevation_deg = -15;
    s->camera.pixel_size_fit = 0;
    s->camera.pixel_size_vox = 0.3;
    s->transfer.n_points = 3;
    s->transfer.points[0] = (vl_tf_point){0, 0, 0, 0, 0};
    s->transfer.points[1] = (vl_tf_point){100, 1, 0.5, 0.2, 0.05};
    s->transfer.points[2] = (vl_tf_point){255, 0.2, 0.6, 1, 0.3};
}

/* Renders every tile of s; the samples taken. */
static uint64_t render_all(vl_renderer *r, const vl_scene *s)
{
    uint64_t taken = 0;
    CHECK(vl_renderer_prepare(r, s) == 0);
    for (uint32_t t = 0; t < vl_renderer_tile_count(r); t++)
        taken += vl_renderer_render_tile(r, t);
    return taken;
}

static void copy_image(const vl_renderer *r, vl_accum *out)
{
    for (uint32_t y = 0; y < H; y++)
        for (uint32_t x = 0; x < W; x++)
            out[y * W + x] = *vl_renderer_pixel(r, x, y);
}

static uint32_t channel(const vl_accum *a, int c)
{
    return c < 3 ? a->c_q30[c] : a->t_q30;
}

/* Cast pixels of one axis of a tile n pixels long, from the test's own reading of the
 * rule: multiples of the stride and the last pixel. The cast pixels i0 <= i <= i1 around
 * pixel i, and i's fraction of the way from i0 to i1. */
static double around(uint32_t i, uint32_t n, uint32_t stride, uint32_t *i0, uint32_t *i1)
{
    *i0 = i / stride * stride;
    *i1 = *i0 == i ? i : *i0 + stride < n - 1 ? *i0 + stride : n - 1;
    return *i1 == *i0 ? 0 : (double)(i - *i0) / (*i1 - *i0);
}

/* Every pixel of r's frame at stride against the full-density image: cast pixels equal
 * bit for bit, the others within tol of the bilinear blend of the four cast pixels
 * around them (in the full image, which holds the same bits there). Returns how many
 * pixels were interpolated. */
static uint32_t check_against_full(const vl_renderer *r, uint32_t tile, uint32_t stride)
{
    /* Each of the two passes rounds its weight to Q16 (at most 2^-17 off) and its result
     * to nearest: at most 2^30 * 2^-17 + 0.5 per pass, so 2^14 + 1 over both. A wrong
     * corner or weight is off by a sizeable part of a neighbour's difference, which on
     * this noisy volume is millions of Q30 units. */
    const double tol = 16384 + 1;
    uint32_t interpolated = 0;
    for (uint32_t y = 0; y < H; y++)
        for (uint32_t x = 0; x < W; x++) {
            uint32_t tx = x / tile * tile, ty = y / tile * tile;
            uint32_t tw = W - tx < tile ? W - tx : tile, th = H - ty < tile ? H - ty : tile;
            uint32_t x0, x1, y0, y1;
            double fx = around(x - tx, tw, stride, &x0, &x1);
            double fy = around(y - ty, th, stride, &y0, &y1);
            const vl_accum *got = vl_renderer_pixel(r, x, y);
            if (x0 == x1 && y0 == y1) {
                CHECK(!memcmp(got, &full[y * W + x], sizeof *got));
                continue;
            }
            interpolated++;
            const vl_accum *p00 = &full[(ty + y0) * W + tx + x0],
                           *p01 = &full[(ty + y0) * W + tx + x1];
            const vl_accum *p10 = &full[(ty + y1) * W + tx + x0],
                           *p11 = &full[(ty + y1) * W + tx + x1];
            for (int c = 0; c < 4; c++) {
                double top = channel(p00, c) * (1 - fx) + channel(p01, c) * fx;
                double bottom = channel(p10, c) * (1 - fx) + channel(p11, c) * fx;
                CHECK_NEAR(channel(got, c), top * (1 - fy) + bottom * fy, tol);
            }
        }
    return interpolated;
}

/* Strides 2 and 4 across tile sizes that are and are not multiples of them, the group
 * loop and the one-ray loop (back to front), nearest and trilinear, orthographic and
 * perspective. */
static void test_sparse_matches_full(vl_volume *v, vl_renderer *r)
{
    const uint32_t tiles[] = {16, 13, 5, 64};
    for (int order = 0; order < 2; order++)
        for (int persp = 0; persp < 2; persp++)
            for (size_t t = 0; t < sizeof tiles / sizeof *tiles; t++)
                for (uint32_t stride = 2; stride <= 4; stride *= 2) {
                    vl_scene s;
                    base_scene(&s);
                    s.render.tile = tiles[t];
                    s.render.order = order ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
                    s.render.interpolation = t == 1 ? VL_NEAREST : VL_TRILINEAR;
                    if (persp) {
                        s.camera.projection = VL_PERSPECTIVE;
                        s.camera.fov_deg = 20;
                    }
                    s.render.ray_stride = 1;
                    uint64_t taken_full = render_all(r, &s);
                    copy_image(r, full);
                    s.render.ray_stride = stride;
                    uint64_t taken = render_all(r, &s);
                    uint32_t n = check_against_full(r, tiles[t], stride);
                    /* at stride s at most ceil(n / s) + 1 of n pixels per axis cast */
                    CHECK(n > W * H / 2);
                    CHECK(taken < taken_full);
                }
    (void)v;
}

/* auto: stride 2 for an orthographic pixel of at most half a voxel, full otherwise and
 * with jitter, and full for perspective views. */
static void test_auto(vl_renderer *r)
{
    static vl_accum two[W * H];
    struct {
        double pixel;
        int jitter, persp;
        uint32_t expect;
    } cases[] = {{0.3, 0, 0, 2}, {0.5, 0, 0, 2}, {0.6, 0, 0, 1}, {0.3, 1, 0, 1}, {0.3, 0, 1, 1}};
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        vl_scene s;
        base_scene(&s);
        s.camera.pixel_size_vox = cases[i].pixel;
        s.render.jitter = cases[i].jitter;
        if (cases[i].persp)
            s.camera.projection = VL_PERSPECTIVE;
        s.render.ray_stride = cases[i].expect;
        render_all(r, &s);
        copy_image(r, two);
        s.render.ray_stride = cases[i].expect == 2 ? 1 : 2; /* the other one differs */
        render_all(r, &s);
        copy_image(r, full);
        CHECK(memcmp(two, full, sizeof two) != 0);
        s.render.ray_stride = VL_RAYS_AUTO;
        render_all(r, &s);
        copy_image(r, full);
        if (memcmp(two, full, sizeof two) != 0)
            fprintf(stderr, "auto, case %zu: not the stride %u image\n", i, cases[i].expect);
        CHECK(memcmp(two, full, sizeof two) == 0);
    }
}

/* Strides other than auto, 1, 2 and 4 are refused. */
static void test_bad_stride(vl_renderer *r)
{
    vl_scene s;
    base_scene(&s);
    s.render.ray_stride = 3;
    CHECK(vl_renderer_prepare(r, &s) == VL_ERR_ARG);
    s.render.ray_stride = 8;
    CHECK(vl_renderer_prepare(r, &s) == VL_ERR_ARG);
}

int main(void)
{
    vl_volume *v = make_volume();
    CHECK(v != NULL);
    vl_renderer *r = NULL;
    CHECK(vl_renderer_create(&r, v, W, H) == 0);
    test_sparse_matches_full(v, r);
    test_auto(r);
    test_bad_stride(r);
    vl_renderer_destroy(r);
    vl_volume_destroy(v);
    TEST_DONE();
}
