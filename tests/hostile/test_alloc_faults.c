/* Fault injection, SQLite-style: the core's allocator hook fails the k-th allocation, for
 * every k, through volume creation, slice loading, renderer creation and a frame. Each run
 * must end in a clean VL_ERR_NOMEM (or success once k passes the last allocation) and free
 * everything it took: the hook counts live blocks, so a leak fails here even without ASan. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "render.h"
#include "vl_alloc.h"
#include "vl_error.h"
#include "volume.h"

static long calls, fail_at, live;

static void *failing_calloc(size_t n, size_t size)
{
    if (calls++ == fail_at)
        return NULL;
    void *p = calloc(n, size);
    if (p)
        live++;
    return p;
}

static void counting_free(void *p)
{
    live--;
    free(p);
}

/* One volume, one renderer, one frame of each algorithm; the first error code, or 0. */
static int run(const vl_scene *s, const uint8_t *voxels, const uint32_t dims[3])
{
    static const double spacing[3] = {1, 1.5, 2};
    vl_volume *vol = NULL;
    vl_renderer *r = NULL;
    vl_value_map map = vl_value_map_for_range(VL_U8, 0, 255);
    int rc = vl_volume_create(&vol, dims, spacing, map);
    if (rc == VL_OK)
        rc = vl_volume_put_all(vol, voxels, VL_U8);
    if (rc == VL_OK)
        rc = vl_renderer_create(&r, vol, s->render.width, s->render.height);
    for (int shells = 0; shells < 2 && rc == VL_OK; shells++) {
        vl_scene frame = *s;
        frame.render.algorithm = shells ? VL_SHELLS : VL_RAYCAST;
        rc = vl_renderer_prepare(r, &frame);
        for (uint32_t t = 0; rc == VL_OK && t < vl_renderer_tile_count(r); t++)
            vl_renderer_render_tile(r, t);
    }
    vl_renderer_destroy(r);
    vl_volume_destroy(vol);
    return rc;
}

int main(void)
{
    static uint8_t voxels[20 * 18 * 16];
    const uint32_t dims[3] = {20, 18, 16};
    for (size_t i = 0; i < sizeof voxels; i++)
        voxels[i] = (uint8_t)(i * 37 % 251);
    vl_scene s;
    vl_scene_defaults(&s);
    s.render.width = 40;
    s.render.height = 30;
    s.render.tile = 16;
    s.render.preintegrated = 1; /* its tables too */
    s.transfer.n_points = 2;
    s.transfer.points[0] = (vl_tf_point){50, 0, 0, 0, 0};
    s.transfer.points[1] = (vl_tf_point){200, 1, 0.8, 0.5, 0.6};
    const vl_allocator hook = {failing_calloc, counting_free};
    vl_set_allocator(&hook);
    int failures = 0;
    long k;
    for (k = 0;; k++) {
        calls = 0;
        live = 0;
        fail_at = k;
        int rc = run(&s, voxels, dims);
        if (live != 0) {
            fprintf(stderr, "allocation %ld failed: %ld block(s) not freed\n", k, live);
            failures++;
        }
        if (rc == VL_OK && calls <= k)
            break; /* k is past the last allocation: the whole run succeeded */
        if (rc != VL_ERR_NOMEM && !(rc == VL_OK && calls > k)) {
            fprintf(stderr, "allocation %ld failed: result %d (%s), not out of memory\n", k, rc,
                    vl_strerror(rc));
            failures++;
        }
        if (k > 100000) {
            fprintf(stderr, "no end to the allocations\n");
            failures++;
            break;
        }
    }
    vl_set_allocator(NULL);
    printf("%ld allocation points failed in turn, %d failure(s)\n", k, failures);
    /* the run must allocate something, or the hook is not in the path at all */
    if (k < 3) {
        fprintf(stderr, "only %ld allocations: the hook is not used\n", k);
        failures++;
    }
    return failures ? 1 : 0;
}
