/* vl_renderer_prepare_changed: a renderer told only what changed (the transfer function,
 * the camera, slices of the volume, the render settings) renders, after any sequence of
 * such changes, the same frame bit for bit as a fresh renderer's full prepare of the
 * same scene. The sequences are random (fixed seeds) and cover the presets, both
 * algorithms, both projections and the effects, so a stage kept that should have been
 * redone shows as a differing pixel. */
#include <string.h>
#include "vl_test.h"
#include "render_internal.h"
#include "scene.h"
#include "volume.h"
#include "vl_error.h"

#define W 61
#define H 47
#define NX 34
#define NY 30
#define NZ 26
#define STEPS 30

static uint32_t seed;
static uint32_t rnd(uint32_t n)
{
    seed = seed * 1664525u + 1013904223u;
    return (seed >> 8) % n;
}

/* A blob with noise, and empty bricks around it so that skipping has work to do; salt
 * moves the blob (so that a new slice turns bricks empty or not) and changes the noise. */
static void fill_slice(uint8_t *out, uint32_t z, uint32_t salt)
{
    int cx = 17 + (int)(salt % 9) - 4, cy = 15 + (int)(salt / 9 % 9) - 4;
    for (uint32_t y = 0; y < NY; y++)
        for (uint32_t x = 0; x < NX; x++) {
            int dx = (int)x - cx, dy = (int)y - cy, dz = (int)z - 13;
            int blob = 255 - 2 * (dx * dx + dy * dy + dz * dz);
            uint32_t h = (x * 73856093u) ^ (y * 19349663u) ^ (z * 83492791u) ^ salt;
            int v = blob > 0 ? blob / 2 + (int)(h >> 27) : 0;
            out[x + NX * y] = (uint8_t)(v > 255 ? 255 : v);
        }
}

static void base_scene(vl_scene *s)
{
    vl_scene_defaults(s);
    s->render.width = W;
    s->render.height = H;
    s->render.step_vox = 0.5;
    s->render.tile = 16;
    s->camera.pixel_size_fit = 0;
    s->camera.pixel_size_vox = 0.8;
    s->transfer.n_points = 3;
    s->transfer.points[0] = (vl_tf_point){0, 0, 0, 0, 0};
    s->transfer.points[1] = (vl_tf_point){90, 1, 0.5, 0.2, 0.08};
    s->transfer.points[2] = (vl_tf_point){255, 0.2, 0.6, 1, 0.4};
}

static void change_transfer(vl_scene *s)
{
    vl_tf_point *p = &s->transfer.points[1 + rnd(2)];
    p->opacity = 0.02 * (1 + rnd(20));
    p->r = 0.05 * rnd(21);
    /* now and then nothing visible below a higher value: other bricks are empty */
    s->transfer.points[1].value = rnd(3) ? 90 : 40 + rnd(160);
}

static void change_camera(vl_scene *s)
{
    s->camera.azimuth_deg = rnd(360);
    s->camera.elevation_deg = (double)rnd(170) - 85;
}

/* The render settings and effects, always a combination the core takes. */
static void change_render(vl_scene *s)
{
    vl_scene_render *rs = &s->render;
    vl_scene_effects *e = &s->effects;
    rs->step_vox = rnd(2) ? 0.5 : 0.75;
    rs->precision = rnd(2) ? VL_PRECISION_HIGH : (vl_precision)rnd(2);
    rs->algorithm = rnd(3) ? VL_RAYCAST : VL_SHELLS;
    rs->preintegrated = rnd(4) == 0;
    rs->skip_empty = rnd(4) != 0;
    rs->ray_stride = rnd(3) ? 1 : 2;
    s->camera.projection = rnd(4) ? VL_ORTHOGRAPHIC : VL_PERSPECTIVE;
    e->shading = e->scattering = e->gradient_opacity = 0;
    if (rs->algorithm == VL_RAYCAST && rs->precision == VL_PRECISION_HIGH && !rs->preintegrated &&
        rnd(4)) {
        e->shading = (int)rnd(2);
        e->gradient_opacity = e->shading && rnd(2);
        e->scattering = s->camera.projection == VL_ORTHOGRAPHIC && (!e->shading || rnd(2));
        e->light_grid = 1u << rnd(3);
    }
}

static void render_all(vl_renderer *r)
{
    for (uint32_t t = 0; t < vl_renderer_tile_count(r); t++)
        vl_renderer_render_tile(r, t);
}

/* Whether the two renderers' frames agree in every bit of every pixel's accumulator. */
static int same_frame(const vl_renderer *a, const vl_renderer *b)
{
    for (uint32_t y = 0; y < H; y++)
        for (uint32_t x = 0; x < W; x++) {
            const vl_accum *p = vl_renderer_pixel(a, x, y), *q = vl_renderer_pixel(b, x, y);
            for (int c = 0; c < 3; c++)
                if (p->c_q30[c] != q->c_q30[c])
                    return 0;
            if (p->t_q30 != q->t_q30)
                return 0;
        }
    return 1;
}

static int run_sequence(vl_volume *vol, uint32_t first_seed, uint64_t *seq)
{
    static uint8_t slice[NX * NY];
    seed = first_seed;
    vl_scene s;
    base_scene(&s);
    vl_renderer *kept = NULL;
    CHECK(vl_renderer_create(&kept, vol, W, H) == VL_OK);
    CHECK(vl_renderer_prepare_changed(kept, &s, VL_CHANGED_CAMERA) == VL_OK); /* first: all */
    int bad = 0;
    for (int step = 0; step < STEPS && kept; step++) {
        unsigned changed = 0;
        uint32_t what = 1 + rnd(15);
        if (what & 1) {
            change_transfer(&s);
            changed |= VL_CHANGED_TRANSFER;
        }
        if (what & 2) {
            change_camera(&s);
            changed |= VL_CHANGED_CAMERA;
        }
        if (what & 4) {
            for (uint32_t n = 1 + rnd(3); n; n--) {
                uint32_t z = rnd(NZ);
                fill_slice(slice, z, seed);
                CHECK(vl_volume_put_slice(vol, z, slice, VL_U8, ++*seq) == VL_OK);
            }
            changed |= VL_CHANGED_SLICES;
        }
        if ((what & 8) && (step == 0 || rnd(2))) {
            change_render(&s);
            changed |= VL_CHANGED_RENDER;
        }
        vl_renderer *fresh = NULL;
        CHECK(vl_renderer_create(&fresh, vol, W, H) == VL_OK);
        if (!fresh)
            break;
        int rc_kept = vl_renderer_prepare_changed(kept, &s, changed);
        int rc_fresh = vl_renderer_prepare(fresh, &s);
        CHECK(rc_kept == VL_OK && rc_fresh == VL_OK);
        render_all(kept);
        render_all(fresh);
        if (!same_frame(kept, fresh)) {
            fprintf(stderr, "seed %u step %d (changed 0x%x): frames differ\n", first_seed, step,
                    changed);
            bad++;
        }
        vl_renderer_destroy(fresh);
    }
    vl_renderer_destroy(kept);
    return bad;
}

int main(void)
{
    static const uint32_t dims[3] = {NX, NY, NZ};
    static const double spacing[3] = {1, 1, 1.2};
    static uint8_t slice[NX * NY];
    vl_volume *vol = NULL;
    CHECK(vl_volume_create(&vol, dims, spacing, vl_value_map_for_range(VL_U8, 0, 255)) == 0);
    if (!vol)
        TEST_DONE();
    uint64_t seq = 0;
    for (uint32_t z = 0; z < NZ; z++) {
        fill_slice(slice, z, 0);
        CHECK(vl_volume_put_slice(vol, z, slice, VL_U8, ++seq) == VL_OK);
    }
    for (uint32_t k = 1; k <= 4; k++)
        CHECK(run_sequence(vol, 977u * k, &seq) == 0);

    /* nothing changed: the frame stays as prepared; bits outside the mask are refused */
    vl_renderer *r = NULL;
    vl_scene s;
    base_scene(&s);
    CHECK(vl_renderer_create(&r, vol, W, H) == VL_OK);
    if (r) {
        CHECK(vl_renderer_prepare(r, &s) == VL_OK);
        CHECK(vl_renderer_prepare_changed(r, &s, 0) == VL_OK);
        CHECK(vl_renderer_prepare_changed(r, &s, VL_CHANGED_ALL + 1) == VL_ERR_ARG);
        vl_renderer_destroy(r);
    }
    vl_volume_destroy(vol);
    TEST_DONE();
}
