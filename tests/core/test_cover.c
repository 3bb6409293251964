/* An orthographic view of a sparse volume casts rays only where a visible brick projects,
 * and only over the depths of the visible bricks it can meet. Both cuts must leave the
 * pixels' bits alone. Every sample they cut lies in an invisible brick, checked ray by
 * ray against the uncut set-up (for random views of random specks, whatever their
 * values), and the four-at-once set-up cuts as the plain one does. And the pictures:
 * bricks seen from many directions, at many steps and pixel sizes, look the same with
 * empty-space skipping as without, in both algorithms and every SIMD setting. */
#include <stdlib.h>
#include <string.h>
#include "cpu.h"
#include "vl_test.h"
#include "core_check.h"
#include "render_internal.h"

#define W 61
#define H 53

static uint32_t lcg(uint32_t *state)
{
    *state = *state * 1664525u + 1013904223u;
    return *state >> 8;
}

static double uniform(uint32_t *state, double lo, double hi)
{
    return lo + (hi - lo) * (double)lcg(state) / 16777216.0;
}

/* Interior sample i of ray w lies in a visible brick. */
static int sample_visible(const vl_renderer *r, const vl_ray_fx *w, uint32_t i)
{
    int64_t p[3];
    for (int a = 0; a < 3; a++)
        p[a] = w->pos_q32[a] + (int64_t)i * w->step_q32[a];
    return vl_renderer_brick_visible(r, p);
}

/* The prepared frame's cuts, pixel by pixel: returns how many interior samples they cut,
 * and counts in *kept those left (and in *quads the four-pixel set-ups compared). */
static uint64_t check_cuts(const vl_renderer *r, uint32_t w, uint32_t h, uint64_t *kept,
                           long *quads)
{
    uint64_t cut = 0;
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            vl_ray_fx whole, ray;
            if (!vl_renderer_setup_whole(r, x, y, &whole))
                continue;
            CHECK(vl_renderer_setup_plain(r, x, y, &ray));
            if (!vl_renderer_covered(r, x, y)) {
                /* the pixel is the background: nothing on its ray may be visible */
                int seen = 0;
                for (uint32_t i = 0; i < whole.n; i++)
                    seen |= sample_visible(r, &whole, i);
                for (int e = 0; e < 2; e++)
                    seen |= whole.end_len_q16[e] &&
                            vl_renderer_brick_visible(r, whole.end_pos_q32[e]);
                if (seen) {
                    fprintf(stderr, "pixel %u %u left out, yet its ray meets a visible brick\n", x,
                            y);
                    vl_test_failures++;
                    return cut;
                }
                cut += whole.n;
                continue;
            }
            /* what is left: the same samples, a run of the whole ray's */
            int64_t skip = ray.k0 - whole.k0;
            int same = skip >= 0 && (ray.n == 0 || skip + ray.n <= whole.n);
            for (int a = 0; a < 3 && same && ray.n; a++)
                same = ray.pos_q32[a] == whole.pos_q32[a] + skip * whole.step_q32[a] &&
                       ray.step_q32[a] == whole.step_q32[a];
            for (int e = 0; e < 2 && same; e++)
                same = ray.end_len_q16[e] == whole.end_len_q16[e] &&
                       !memcmp(ray.end_pos_q32[e], whole.end_pos_q32[e], sizeof ray.end_pos_q32[e]);
            if (!same) {
                fprintf(stderr, "pixel %u %u: the cut ray is not a run of the whole one\n", x, y);
                vl_test_failures++;
                return cut;
            }
            for (uint32_t i = 0; i < whole.n; i++) {
                int inside = ray.n && i >= (uint32_t)skip && i < (uint32_t)skip + ray.n;
                if (inside)
                    continue;
                cut++;
                if (sample_visible(r, &whole, i)) {
                    fprintf(stderr, "pixel %u %u: sample %u cut, yet in a visible brick\n", x, y,
                            i);
                    vl_test_failures++;
                    return cut;
                }
            }
            *kept += ray.n;
        }
    /* four or eight at a time, where the frame has it: the same rays, cut the same way */
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t n = 4; n <= 8; n += 4)
            for (uint32_t x = 0; x + n <= w; x += n) {
                vl_ray_fx q[8], p;
                vl_ray_fx *const qp[8] = {&q[0], &q[1], &q[2], &q[3], &q[4], &q[5], &q[6], &q[7]};
                int hits = n == 4 ? vl_renderer_setup_quad(r, x, y, qp)
                                  : vl_renderer_setup_eight(r, x, y, qp);
                if (hits < 0)
                    continue;
                (*quads)++;
                for (uint32_t l = 0; l < n; l++) {
                    int hit = vl_renderer_setup_plain(r, x + l, y, &p);
                    if (hit != (hits >> l & 1) || (hit && !same_ray(&p, &q[l]))) {
                        fprintf(stderr, "pixel %u %u: the %u-at-once set-up cuts otherwise\n",
                                x + l, y, n);
                        vl_test_failures++;
                        return cut;
                    }
                }
            }
    return cut;
}

/* Random specks: each voxel lit with probability 1 / every, so that some bricks are
 * visible and most are not, wherever they fall. */
static void specks(uint8_t *data, size_t count, uint32_t every, uint32_t *rng)
{
    for (size_t i = 0; i < count; i++)
        data[i] = lcg(rng) % every == 0 ? (uint8_t)(30 + lcg(rng) % 226) : 0;
}

int main(void)
{
    /* Brick (i, j, k) reads padded voxels [8i, 8i + 8], the unpadded [8i - 1, 8i + 7].
     * Its inner voxels filled, [8i, 8i + 6] unpadded, it is visible and its neighbours
     * are not, and its visible samples reach nearly every corner of its box, where a
     * depth range that is too tight would cut them. */
    const uint32_t dims[3] = {64, 56, 48};
    const double spacing[3] = {1, 1.5, 0.75};
    size_t count = (size_t)dims[0] * dims[1] * dims[2];
    uint8_t *data = calloc(count, 1);
    uint32_t rng = 12345;
    const int bricks = 6;
    for (int b = 0; b < bricks; b++) {
        uint32_t at[3];
        for (int a = 0; a < 3; a++)
            at[a] = 1 + lcg(&rng) % (dims[a] / 8 - 1);
        uint8_t value = (uint8_t)(200 + lcg(&rng) % 56);
        for (uint32_t z = 8 * at[2]; z < 8 * at[2] + 7; z++)
            for (uint32_t y = 8 * at[1]; y < 8 * at[1] + 7; y++)
                for (uint32_t x = 8 * at[0]; x < 8 * at[0] + 7; x++)
                    data[x + dims[0] * (y + (size_t)dims[1] * z)] = value;
    }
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
    s.render.tile = 16;
    s.transfer.n_points = 3;
    s.transfer.points[0] = (vl_tf_point){0, 0, 0, 0, 0};
    s.transfer.points[1] = (vl_tf_point){20, 0.3, 0.6, 1, 0};
    s.transfer.points[2] = (vl_tf_point){255, 1, 0.8, 0.4, 0.35};
    s.camera.projection = VL_ORTHOGRAPHIC;

    int compared = 0, lit_views = 0;
    uint64_t all = 0, skipped = 0;
    for (int view = 0; view < 24; view++) {
        s.camera.azimuth_deg = uniform(&rng, -180, 180);
        s.camera.elevation_deg = uniform(&rng, -89, 89);
        s.camera.roll_deg = uniform(&rng, -45, 45);
        if (view % 6 == 5) { /* along an axis: the set-up of one ray at a time */
            s.camera.azimuth_deg = 90.0 * (view % 4);
            s.camera.elevation_deg = 0;
        }
        s.camera.pixel_size_fit = view % 3 != 0;
        s.camera.pixel_size_vox = uniform(&rng, 0.6, 2.0);
        s.render.step_vox = view % 4 == 0 ? uniform(&rng, 1.5, 4.0) : uniform(&rng, 0.2, 1.2);
        s.render.jitter = view % 2;
        s.render.precision = (vl_precision)(view % 3);
        s.render.algorithm = VL_RAYCAST;
        s.render.skip_empty = 0;
        s.render.simd = 0;
        all += render_frame(r, &s, base);
        int lit = 0;
        for (size_t i = 0; i < W * H * 3; i++)
            lit += base[i] > 0.05f;
        lit_views += lit > 30;
        for (int alg = 0; alg < 2; alg++)
            for (int simd = 0; simd < 3; simd++) { /* off, widest, avx2 */
                s.render.algorithm = alg ? VL_SHELLS : VL_RAYCAST;
                s.render.skip_empty = 1;
                s.render.simd = simd == 2 ? VL_SIMD_AVX2 : simd;
                uint64_t n = render_frame(r, &s, img);
                if (!alg && !simd)
                    skipped += n;
                if (memcmp(base, img, sizeof img)) {
                    fprintf(stderr,
                            "differs: view %d (azimuth %.3f elevation %.3f roll %.3f "
                            "step %.3f) shells %d simd %d\n",
                            view, s.camera.azimuth_deg, s.camera.elevation_deg, s.camera.roll_deg,
                            s.render.step_vox, alg, simd);
                    vl_test_failures++;
                }
                compared++;
            }
    }
    CHECK(compared == 24 * 6);
    CHECK(lit_views >= 20); /* pictures of the bricks, not blanks */
    printf("samples without skipping %llu, with %llu\n", (unsigned long long)all,
           (unsigned long long)skipped);
    CHECK(skipped * 4 < all); /* and the cuts do cut */

    /* The cuts ray by ray, on random specks and on the bricks above. */
    uint64_t cut = 0, kept = 0;
    long quads = 0;
    for (int view = 0; view < 40; view++) {
        if (view % 2 == 0) {
            specks(data, count, 2000 + lcg(&rng) % 20000, &rng);
            vl_volume_put_all(v, data, VL_U8);
        }
        s.camera.azimuth_deg = uniform(&rng, -180, 180);
        s.camera.elevation_deg = uniform(&rng, -89, 89);
        s.camera.roll_deg = uniform(&rng, -45, 45);
        s.camera.pixel_size_fit = view % 3 != 0;
        s.camera.pixel_size_vox = uniform(&rng, 0.4, 2.0);
        s.render.step_vox = view % 4 == 0 ? uniform(&rng, 1.5, 4.0) : uniform(&rng, 0.2, 1.2);
        s.render.jitter = view % 2;
        s.render.skip_empty = 1;
        s.render.simd = view / 2 % 2;            /* the cover built one block or four at a time */
        s.render.tile = view % 5 == 4 ? 10 : 16; /* tiles of whole cover blocks, or not */
        CHECK(vl_renderer_prepare(r, &s) == 0);
        vl_renderer_cover_tiles(r);
        cut += check_cuts(r, W, H, &kept, &quads);
    }
    printf(
        "cuts checked: %llu samples cut, %llu kept; %ld set-ups of four or eight pixels compared\n",
        (unsigned long long)cut, (unsigned long long)kept, quads);
    CHECK(cut > kept); /* the cover does cut, on most of the rays' length */
    CHECK(quads > 0 || !vl_cpu_avx2());

    vl_renderer_destroy(r);
    vl_volume_destroy(v);
    free(data);
    TEST_DONE();
}
