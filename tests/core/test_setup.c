/* Rays set up four at once (AVX2, orthographic views) or eight (AVX-512) are the plain C
 * set-up's, field by field, for random views, volumes, pixel sizes and jitter, and for rays that graze the
 * box's faces or run nearly along an axis. */
#include <stdlib.h>
#include <string.h>
#include "cpu.h"
#include "vl_test.h"
#include "core_check.h"
#include "render_internal.h"

static uint32_t seed = 12345;

static double uniform(double lo, double hi)
{
    seed = seed * 1664525u + 1013904223u;
    return lo + (hi - lo) * (seed >> 8) / 16777216.0;
}

/* Angles that put rays along the box's faces and edges, or nearly along an axis. */
static double angle(void)
{
    static const double edge[] = {0.001, -0.001, 45, -45, 89.999, 90.001, 1e-9, 135, 30};
    return uniform(0, 1) < 0.3 ? edge[(int)uniform(0, 9)] : uniform(-180, 180);
}

int main(void)
{
    long quads = 0, eights = 0, hits = 0, misses = 0, shallow = 0;
    for (int trial = 0; trial < 400; trial++) {
        uint32_t dims[3];
        double spacing[3];
        for (int a = 0; a < 3; a++) {
            dims[a] = 1 + (uint32_t)uniform(0, trial % 7 == 0 ? 3 : 40);
            spacing[a] = trial % 3 ? 1 : uniform(0.3, 2.5);
        }
        vl_volume *v = NULL;
        CHECK(vl_volume_create(&v, dims, spacing, vl_value_map_for_range(VL_U8, 0, 255)) == 0);
        vl_scene s;
        vl_scene_defaults(&s);
        s.render.skip_empty = 0; /* whole rays: an empty volume's cover would cut them all
                                  * (test_cover compares the cuts) */
        s.render.width = 4 + (uint32_t)uniform(0, 60);
        s.render.height = 1 + (uint32_t)uniform(0, 30);
        s.render.step_vox = trial % 5 ? uniform(0.05, 3) : 1;
        s.render.jitter = trial % 2;
        s.camera.projection = VL_ORTHOGRAPHIC;
        s.camera.azimuth_deg = angle();
        s.camera.elevation_deg = angle() / 2;
        s.camera.roll_deg = trial % 4 ? angle() : 0;
        s.camera.pixel_size_fit = trial % 3 != 0;
        s.camera.pixel_size_vox = uniform(0.1, 4);
        vl_renderer *r = NULL;
        CHECK(vl_renderer_create(&r, v, s.render.width, s.render.height) == 0);
        CHECK(vl_renderer_prepare(r, &s) == 0);
        for (uint32_t y = 0; y < s.render.height; y++)
            for (uint32_t w = 4; w <= 8; w += 4) /* four and eight at once */
                for (uint32_t x = 0; x + w <= s.render.width; x += w) {
                    vl_ray_fx quad[8], plain;
                    vl_ray_fx *const lane[8] = {&quad[0], &quad[1], &quad[2], &quad[3],
                                                &quad[4], &quad[5], &quad[6], &quad[7]};
                    int got = w == 4 ? vl_renderer_setup_quad(r, x, y, lane)
                                     : vl_renderer_setup_eight(r, x, y, lane);
                    if (got < 0)
                        continue;
                    quads++;
                    eights += w == 8;
                    for (uint32_t l = 0; l < w; l++) {
                        int hit = vl_renderer_setup_plain(r, x + l, y, &plain);
                        if (hit != (got >> l & 1)) {
                            fprintf(stderr, "trial %d pixel (%u, %u): hit %d against %d\n", trial,
                                    x + l, y, got >> l & 1, hit);
                            vl_test_failures++;
                            continue;
                        }
                        hits += hit;
                        misses += !hit;
                        shallow += hit && plain.n == 0;
                        if (hit && !same_ray(&quad[l], &plain)) {
                            fprintf(stderr, "trial %d pixel (%u, %u): the rays differ\n", trial,
                                    x + l, y);
                            vl_test_failures++;
                        }
                    }
                }
        vl_renderer_destroy(r);
        vl_volume_destroy(v);
    }
    printf("%ld set-ups of four or eight compared (%ld of eight): %ld rays hit (%ld without "
           "interior samples), %ld miss\n",
           quads, eights, hits, shallow, misses);
    /* where the CPU has the four-at-once set-up, it must have been compared, on all kinds
     * of rays (the orthographic views with an axis-aligned direction have none) */
    if (vl_cpu_avx2())
        CHECK(quads > 10000 && misses > 1000 && shallow > 10);
    if (vl_cpu_avx512())
        CHECK(eights > 5000);
    TEST_DONE();
}
