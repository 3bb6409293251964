/* The shells compositor and empty-space skipping change nothing: same bits as the ray
 * caster without skipping, for every preset, sampler and option, ortho and perspective,
 * the eye inside the volume included. */
#include <stdlib.h>
#include <string.h>
#include "cpu.h"
#include "vl_test.h"
#include "core_check.h"
#include "render.h"
#include "raycast.h"
#include "vl_alloc.h"

#define W 53
#define H 47

/* A sparse volume: a few blobs in zeros, so that most bricks are empty and skipping
 * really skips. */
static void fill(uint8_t *v, const uint32_t d[3])
{
    for (uint32_t z = 0; z < d[2]; z++)
        for (uint32_t y = 0; y < d[1]; y++)
            for (uint32_t x = 0; x < d[0]; x++) {
                int dx = (int)x - 12, dy = (int)y - 20, dz = (int)z - 9;
                int r2 = dx * dx + dy * dy + dz * dz;
                int ex = (int)x - 30, ey = (int)y - 8, ez = (int)z - 25;
                int s2 = ex * ex + ey * ey + ez * ez;
                int val = r2 < 64 ? 220 - 3 * r2 : s2 < 36 ? 120 + (int)((x * 7 + y * 13) % 60) : 0;
                v[x + d[0] * (y + d[1] * z)] = (uint8_t)val;
            }
}

/* How many channels of an image are lit: comparisons must be of pictures, not blanks. */
static int lit_channels(const float *img)
{
    int n = 0;
    for (size_t i = 0; i < W * H * 3; i++)
        n += img[i] > 0.01f;
    return n;
}

/* An allocator that refuses the first block of one size (an 8-bit volume's z-pairs,
 * two bytes a voxel, the only block of that size it asks for). */
static size_t refused_size;
static int refused_seen;

static void *refusing_calloc(size_t n, size_t size)
{
    if (n * size == refused_size && refused_seen++ == 0)
        return NULL;
    return calloc(n, size);
}

int main(void)
{
    const uint32_t dims[3] = {41, 33, 37};
    const double spacing[3] = {1, 1, 1.25};
    uint8_t *data = malloc(41 * 33 * 37);
    fill(data, dims);
    vl_volume *v = NULL;
    CHECK(vl_volume_create(&v, dims, spacing, vl_value_map_for_range(VL_U8, 0, 255)) == 0);
    vl_volume_put_all(v, data, VL_U8);
    vl_renderer *r = NULL;
    CHECK(vl_renderer_create(&r, v, W, H) == 0);
    static float base[W * H * 3], img[W * H * 3];

    vl_scene s;
    vl_scene_defaults(&s);
    s.render.width = W;
    s.render.height = H;
    s.render.step_vox = 0.37;
    s.render.tile = 16;
    s.transfer.n_points = 4;
    s.transfer.points[0] = (vl_tf_point){0, 0, 0, 0, 0};
    s.transfer.points[1] = (vl_tf_point){60, 0.2, 0.3, 1, 0};
    s.transfer.points[2] = (vl_tf_point){150, 1, 0.5, 0.2, 0.3};
    s.transfer.points[3] = (vl_tf_point){255, 1, 1, 1, 0.9};

    int compared = 0, lit = 0;
    for (int cam = 0; cam < 3; cam++)
        for (int prec = 0; prec < 3; prec++)
            for (int opt = 0; opt < 4; opt++) {
                s.camera.projection = cam ? VL_PERSPECTIVE : VL_ORTHOGRAPHIC;
                s.camera.distance_fit = cam != 2;
                s.camera.distance = 0; /* cam 2: the eye at the centre */
                s.camera.azimuth_deg = 25 + 40 * cam;
                s.camera.elevation_deg = 15;
                s.render.precision = (vl_precision)prec;
                s.render.interpolation = opt == 1 ? VL_NEAREST : VL_TRILINEAR;
                s.render.jitter = opt == 2;
                s.render.preintegrated = opt == 3;
                s.render.algorithm = VL_RAYCAST;
                s.render.skip_empty = 0;
                s.render.simd = 0;
                render_frame(r, &s, base);
                for (int alg = 0; alg < 2; alg++)
                    for (int skip = 0; skip < 2; skip++)
                        for (int simd = 0; simd < 3; simd++) { /* off, widest, avx2 */
                            if (!alg && !skip && !simd)
                                continue;
                            s.render.algorithm = alg ? VL_SHELLS : VL_RAYCAST;
                            s.render.skip_empty = skip;
                            s.render.simd = simd == 2 ? VL_SIMD_AVX2 : simd;
                            render_frame(r, &s, img);
                            if (memcmp(base, img, sizeof img)) {
                                fprintf(stderr,
                                        "differs: camera %d precision %d option %d "
                                        "shells %d skip %d simd %d\n",
                                        cam, prec, opt, alg, skip, simd);
                                vl_test_failures++;
                            }
                            compared++;
                        }
                for (size_t i = 0; i < W * H * 3; i++)
                    lit += base[i] > 0.05f;
            }
    CHECK(compared == 3 * 3 * 4 * 11);
    printf("SIMD sample path on this CPU: %s; 16 lanes: %s\n", vl_cpu_avx2() ? "yes" : "no",
           vl_cpu_avx512() ? "yes" : "no");
    CHECK(lit > 36 * W * H / 10); /* the comparisons are of real pictures, not blanks */

    /* A grey table composites one channel and copies it: the red and green channels must
     * be the bits that a table differing only in blue (composited in colour) gives. */
    int grey_compared = 0;
    for (int prec = 0; prec < 3; prec++)
        for (int alg = 0; alg < 2; alg++)
            for (int simd = 0; simd < 3; simd++) {
                s.render.precision = (vl_precision)prec;
                s.render.algorithm = alg ? VL_SHELLS : VL_RAYCAST;
                s.render.simd = simd == 2 ? VL_SIMD_AVX2 : simd;
                s.render.skip_empty = 1;
                s.render.interpolation = VL_TRILINEAR;
                s.render.jitter = 0;
                s.render.preintegrated = 0;
                for (int i = 0; i < 4; i++)
                    s.transfer.points[i].r = s.transfer.points[i].g = s.transfer.points[i].b =
                        0.1 + 0.3 * i;
                render_frame(r, &s, base);
                for (int i = 1; i < 4; i++)
                    s.transfer.points[i].b = 0.05 + 0.2 * i;
                render_frame(r, &s, img);
                for (size_t i = 0; i < W * H; i++)
                    if (base[3 * i] != img[3 * i] || base[3 * i + 1] != img[3 * i + 1] ||
                        base[3 * i + 2] != base[3 * i]) {
                        fprintf(stderr, "grey differs: precision %d shells %d simd %d pixel %zu\n",
                                prec, alg, simd, i);
                        vl_test_failures++;
                        break;
                    }
                grey_compared++;
            }
    CHECK(grey_compared == 18);

    /* Writing one slice updates its bricks: after changing slice 9, the bricks must equal
     * those of a volume built whole from the changed data. */
    for (uint32_t i = 0; i < 41 * 33; i++)
        data[9 * 41 * 33 + i] = (uint8_t)(i * 31);
    CHECK(vl_volume_put_slice(v, 9, data + 9 * 41 * 33, VL_U8, 1) == 0);
    vl_volume *w = NULL;
    CHECK(vl_volume_create(&w, dims, spacing, vl_value_map_for_range(VL_U8, 0, 255)) == 0);
    vl_volume_put_all(w, data, VL_U8);
    vl_bricks a = vl_volume_bricks(v), b = vl_volume_bricks(w);
    size_t n = (size_t)a.n[0] * a.n[1] * a.n[2];
    CHECK(!memcmp(a.min_q16, b.min_q16, n * 2) && !memcmp(a.max_q16, b.max_q16, n * 2));
    /* so must the z-pairs the SIMD sampler reads (8-bit data, where it has them) */
    vl_voxels xa = vl_volume_voxels(v), xb = vl_volume_voxels(w);
    CHECK((xa.zpair != NULL) == vl_cpu_avx2());
    if (xa.zpair && xb.zpair)
        CHECK(!memcmp(xa.zpair, xb.zpair, xa.stride_z * (dims[2] + 2) * sizeof *xa.zpair));
    /* and the renderer sees the new slice, skipping or not (in a view that shows it) */
    s.render.simd = 1;
    s.camera.projection = VL_ORTHOGRAPHIC;
    s.camera.distance_fit = 1;
    s.render.algorithm = VL_RAYCAST;
    s.render.preintegrated = 0; /* pre-integrated segments never skip */
    s.render.skip_empty = 0;
    uint64_t all = render_frame(r, &s, base);
    s.render.skip_empty = 1;
    uint64_t skipped = render_frame(r, &s, img);
    CHECK(!memcmp(base, img, sizeof img));
    CHECK(lit_channels(base) > 100);
    /* and skipping does skip: most of this volume is empty */
    printf("samples without skipping %llu, with %llu\n", (unsigned long long)all,
           (unsigned long long)skipped);
    CHECK(skipped < all / 2);

    /* Without the memory for z-pairs a volume still works, and renders the same bits:
     * the sampler reads the bytes. */
    vl_voxels vx = vl_volume_voxels(w);
    refused_size = vx.stride_z * (dims[2] + 2) * sizeof *vx.zpair;
    vl_allocator refusing = {refusing_calloc, free};
    vl_set_allocator(&refusing);
    vl_volume *u = NULL;
    CHECK(vl_volume_create(&u, dims, spacing, vl_value_map_for_range(VL_U8, 0, 255)) == 0);
    vl_set_allocator(NULL);
    CHECK(refused_seen == (vl_cpu_avx2() ? 1 : 0));
    vl_volume_put_all(u, data, VL_U8);
    CHECK(vl_volume_voxels(u).zpair == NULL);
    vl_renderer *ru = NULL;
    CHECK(vl_renderer_create(&ru, u, W, H) == 0);
    for (int cam = 0; cam < 3; cam++)
        for (int prec = 0; prec < 3; prec++) { /* the partial segments' reads, q8 and q15 */
            s.camera.azimuth_deg = 25 +
                                   40 * cam; /* both kinds of SIMD reads where there are z-pairs */
            s.render.precision = (vl_precision)prec;
            render_frame(r, &s, base);
            render_frame(ru, &s, img);
            CHECK(!memcmp(base, img, sizeof img));
            CHECK(lit_channels(base) > 100);
        }
    vl_renderer_destroy(ru);
    vl_volume_destroy(u);

    vl_volume_destroy(w);
    vl_renderer_destroy(r);
    vl_volume_destroy(v);
    free(data);
    TEST_DONE();
}
