/* bench_prepare_changed: the time of vl_renderer_prepare_changed told one kind of change
 * (the transfer function, the camera, some slices) against the same prepare told
 * VL_CHANGED_ALL, on a kiosk-sized frame, alternating, medians. Prepare only (no tiles).
 *
 *   bench_prepare_changed [RUNS] [--effects]
 *
 * RUNS (default 41) prepares per kind and mask; --effects switches shading and single
 * scattering on, so that the normal field and the light volume are part of the prepare. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "render.h"
#include "scene.h"
#include "volume.h"
#include "vl_error.h"

#define NX 256
#define NY 256
#define NZ 160
#define MAX_RUNS 1001

static double now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec / 1e6;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, by_value);
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

/* Slice z of three soft blobs in empty space (so that bricks are skipped), with seq
 * changing the noise. */
static void fill_slice(uint8_t *out, uint32_t z, uint32_t salt)
{
    static const int c[3][3] = {{80, 90, 60}, {170, 150, 90}, {120, 190, 110}};
    for (uint32_t y = 0; y < NY; y++)
        for (uint32_t x = 0; x < NX; x++) {
            int best = 0;
            for (int b = 0; b < 3; b++) {
                int dx = (int)x - c[b][0], dy = (int)y - c[b][1], dz = (int)z - c[b][2];
                int v = 255 - (dx * dx + dy * dy + dz * dz) / 12;
                best = v > best ? v : best;
            }
            uint32_t h = (x * 73856093u) ^ (y * 19349663u) ^ (z * 83492791u) ^ salt;
            out[x + NX * y] = (uint8_t)(best > 0 ? (best * 7 + (int)(h >> 29)) / 8 : 0);
        }
}

typedef enum { KIND_TRANSFER, KIND_CAMERA, KIND_SLICES, N_KINDS } kind;
static const char *const kind_name[N_KINDS] = {"transfer", "camera", "slices"};
static const unsigned kind_mask[N_KINDS] = {VL_CHANGED_TRANSFER, VL_CHANGED_CAMERA,
                                            VL_CHANGED_SLICES};

static void change(kind k, vl_scene *s, vl_volume *vol, uint64_t *seq, uint8_t *slice)
{
    if (k == KIND_TRANSFER) {
        s->transfer.points[1].opacity = s->transfer.points[1].opacity > 0.1 ? 0.05 : 0.2;
    } else if (k == KIND_CAMERA) {
        s->camera.azimuth_deg += 1;
    } else {
        uint32_t z = (uint32_t)(*seq % NZ);
        fill_slice(slice, z, (uint32_t)*seq);
        vl_volume_put_slice(vol, z, slice, VL_U8, ++*seq);
    }
}

int main(int argc, char **argv)
{
    int runs = 41, effects = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--effects")) {
            effects = 1;
        } else {
            char *end;
            long n = strtol(argv[i], &end, 10);
            if (*end || n < 1 || n > MAX_RUNS) {
                fprintf(stderr, "bench_prepare_changed: RUNS must be 1 .. %d, not '%s'\n", MAX_RUNS,
                        argv[i]);
                return 1;
            }
            runs = (int)n;
        }
    }
    static uint8_t slice[NX * NY];
    const uint32_t dims[3] = {NX, NY, NZ};
    const double spacing[3] = {1, 1, 1};
    vl_volume *vol = NULL;
    vl_renderer *r = NULL;
    if (vl_volume_create(&vol, dims, spacing, vl_value_map_for_range(VL_U8, 0, 255)) ||
        vl_renderer_create(&r, vol, 800, 480)) {
        fprintf(stderr, "bench_prepare_changed: out of memory\n");
        return 1;
    }
    uint64_t seq = 0;
    for (uint32_t z = 0; z < NZ; z++) {
        fill_slice(slice, z, 0);
        vl_volume_put_slice(vol, z, slice, VL_U8, ++seq);
    }
    vl_scene s;
    vl_scene_defaults(&s);
    s.render.width = 800;
    s.render.height = 480;
    s.render.step_vox = 1;
    s.camera.azimuth_deg = 30;
    s.camera.elevation_deg = -20;
    s.transfer.n_points = 3;
    s.transfer.points[0] = (vl_tf_point){40, 0, 0, 0, 0};
    s.transfer.points[1] = (vl_tf_point){120, 1, 0.6, 0.3, 0.2};
    s.transfer.points[2] = (vl_tf_point){255, 1, 1, 1, 0.8};
    s.effects.shading = s.effects.scattering = effects;
    if (vl_renderer_prepare(r, &s)) {
        fprintf(stderr, "bench_prepare_changed: the scene was refused\n");
        return 1;
    }
    static double t_all[MAX_RUNS], t_mask[MAX_RUNS];
    printf("prepare, 800 x 480, volume %u x %u x %u u8, effects %s; medians of %d\n", NX, NY, NZ,
           effects ? "shading + scattering" : "off", runs);
    printf("%-9s %10s %10s %7s\n", "change", "all_ms", "masked_ms", "ratio");
    for (int k = 0; k < N_KINDS; k++) {
        for (int i = 0; i < runs; i++) {
            for (int m = 0; m < 2; m++) { /* alternate: ALL, then the mask */
                change((kind)k, &s, vol, &seq, slice);
                double t0 = now_ms();
                int rc = vl_renderer_prepare_changed(r, &s, m ? kind_mask[k] : VL_CHANGED_ALL);
                double dt = now_ms() - t0;
                if (rc) {
                    fprintf(stderr, "bench_prepare_changed: prepare failed: %s\n", vl_strerror(rc));
                    return 1;
                }
                (m ? t_mask : t_all)[i] = dt;
            }
        }
        double a = median(t_all, runs), b = median(t_mask, runs);
        printf("%-9s %10.3f %10.3f %7.3f\n", kind_name[k], a, b, b / a);
    }
    vl_renderer_destroy(r);
    vl_volume_destroy(vol);
    return 0;
}
