/* The same scene gives the same bytes for every tile size, tile order and thread count:
 * a dense volume in perspective, and a sparse one seen orthographically, whose cover the
 * threads fill band by band as they render. */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include "vl_test.h"
#include "render.h"
#include "vl_error.h"

#define W 97
#define H 61

typedef struct {
    vl_renderer *r;
    atomic_uint next;
} job;

static void *worker(void *arg)
{
    job *j = arg;
    for (uint32_t t; (t = atomic_fetch_add(&j->next, 1)) < vl_renderer_tile_count(j->r);)
        vl_renderer_render_tile(j->r, t);
    return NULL;
}

/* Renders with `threads` threads taking tiles in turn; reverse = one thread, last tile first. */
static void render(vl_renderer *r, const vl_scene *s, int threads, int reverse, vl_format f,
                   uint8_t *out, float *fl)
{
    CHECK(vl_renderer_prepare(r, s) == 0);
    if (reverse) {
        for (uint32_t t = vl_renderer_tile_count(r); t-- > 0;)
            vl_renderer_render_tile(r, t);
    } else {
        job j = {r, 0};
        pthread_t tid[8];
        for (int i = 0; i < threads; i++)
            pthread_create(&tid[i], NULL, worker, &j);
        for (int i = 0; i < threads; i++)
            pthread_join(tid[i], NULL);
    }
    vl_renderer_read_pixels(r, f, out, W * vl_format_bytes_per_pixel(f));
    vl_renderer_read_float(r, fl);
}

int main(void)
{
    const uint32_t dims[3] = {33, 21, 27};
    const double spacing[3] = {1, 1.5, 0.75};
    uint16_t *data = malloc(33 * 21 * 27 * sizeof *data);
    for (uint32_t i = 0; i < 33 * 21 * 27; i++)
        data[i] = (uint16_t)((i * 2654435761u) >> 20);
    vl_volume *v = NULL;
    CHECK(vl_volume_create(&v, dims, spacing, vl_value_map_for_range(VL_U16, 0, 4095)) == 0);
    vl_volume_put_all(v, data, VL_U16);
    vl_renderer *r = NULL;
    CHECK(vl_renderer_create(&r, v, W, H) == 0);

    vl_scene s;
    vl_scene_defaults(&s);
    s.render.width = W;
    s.render.height = H;
    s.render.dither = 1;
    s.camera.projection = VL_PERSPECTIVE;
    s.camera.azimuth_deg = 20;
    s.camera.elevation_deg = 35;
    s.transfer.n_points = 3;
    s.transfer.points[0] = (vl_tf_point){500, 0, 0, 1, 0};
    s.transfer.points[1] = (vl_tf_point){2000, 1, 0.3, 0, 0.1};
    s.transfer.points[2] = (vl_tf_point){4095, 1, 1, 1, 0.6};

    const vl_format formats[] = {VL_GREY8, VL_RGB888, VL_RGB565, VL_XRGB8888};
    static uint8_t base[W * H * 4], img[W * H * 4];
    static float base_f[W * H * 3], img_f[W * H * 3];
    for (size_t fi = 0; fi < 4; fi++) {
        vl_format f = formats[fi];
        size_t bytes = (size_t)W * H * vl_format_bytes_per_pixel(f);
        s.render.tile = 32;
        render(r, &s, 1, 0, f, base, base_f);
        const uint32_t tiles[] = {1, 7, 16, 64, 128};
        for (size_t t = 0; t < 5; t++)
            for (int threads = 1; threads <= 4; threads++) {
                s.render.tile = tiles[t];
                render(r, &s, threads, threads == 4, f, img, img_f);
                CHECK(memcmp(base, img, bytes) == 0);
                CHECK(memcmp(base_f, img_f, sizeof img_f) == 0);
            }
    }
    /* the picture is not empty: the check above would pass for a blank frame */
    int lit = 0;
    for (size_t i = 0; i < (size_t)W * H * 3; i++)
        lit += base_f[i] > 0.05f;
    CHECK(lit > W * H / 4);

    /* sparse: a few balls in zeros, most bricks empty, so the view has a cover */
    for (uint32_t z = 0, i = 0; z < 27; z++)
        for (uint32_t y = 0; y < 21; y++)
            for (uint32_t x = 0; x < 33; x++, i++) {
                int dx = (int)x - 8, dy = (int)y - 10, dz = (int)z - 7;
                int ex = (int)x - 25, ey = (int)y - 6, ez = (int)z - 19;
                int d2 = dx * dx + dy * dy + dz * dz, e2 = ex * ex + ey * ey + ez * ez;
                data[i] = (uint16_t)(d2 < 20   ? 4000 - 150 * d2
                                     : e2 < 12 ? 2500 + 40 * (int)(i % 7)
                                               : 0);
            }
    vl_volume_put_all(v, data, VL_U16);
    s.camera.projection = VL_ORTHOGRAPHIC;
    s.render.tile = 32;
    render(r, &s, 1, 0, VL_RGB888, base, base_f);
    int lit_sparse = 0;
    for (size_t i = 0; i < (size_t)W * H * 3; i++)
        lit_sparse += base_f[i] > 0.05f;
    CHECK(lit_sparse > 300);
    const uint32_t sparse_tiles[] = {4, 8, 10, 20, 32, 64};
    for (int rep = 0; rep < 3; rep++) /* threads race differently each time */
        for (size_t t = 0; t < 6; t++)
            for (int threads = 1; threads <= 4; threads++) {
                s.render.tile = sparse_tiles[t];
                render(r, &s, threads, threads == 4 && rep == 0, VL_RGB888, img, img_f);
                CHECK(memcmp(base, img, (size_t)W * H * 3) == 0);
                CHECK(memcmp(base_f, img_f, sizeof img_f) == 0);
            }

    /* The shells loop gives the ray caster's bits with its per-thread working memory:
     * fewer sets than threads (so threads wait for each other's), and a tile of 128 over
     * the whole 97 x 61 image, more pixels than a set holds (4096), rendered in bands. */
    s.render.algorithm = VL_SHELLS;
    CHECK(vl_renderer_set_workers(r, 0) == VL_ERR_ARG);
    CHECK(vl_renderer_set_workers(r, 2) == 0);
    const uint32_t shell_tiles[] = {7, 32, 128};
    for (size_t t = 0; t < 3; t++)
        for (int threads = 1; threads <= 4; threads++) {
            s.render.tile = shell_tiles[t];
            render(r, &s, threads, 0, VL_RGB888, img, img_f);
            CHECK(memcmp(base, img, (size_t)W * H * 3) == 0);
            CHECK(memcmp(base_f, img_f, sizeof img_f) == 0);
        }

    vl_renderer_destroy(r);
    vl_volume_destroy(v);
    free(data);
    TEST_DONE();
}
