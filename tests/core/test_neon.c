/* The NEON sampler gives the scalar sampler's bits: chunk by chunk on random and edge
 * positions, directions and voxel values, and whole frames with the SIMD path on and off. */
#include <stdlib.h>
#include <string.h>
#if defined(__arm__)
#include <sys/auxv.h>
#endif
#include "vl_test.h"
#include "core_check.h"
#include "backend_neon.h"
#include "vl_fixed.h"

/* The scalar sampler's arithmetic, restated: sample() of src/raycast_loops.c. */
static uint32_t lerp_ref(int32_t a, int32_t b, int32_t w, int q8)
{
    return (uint32_t)(q8 ? a + (((b - a) * w + 128) >> 8) : vl_lerp_q15(a, b, w));
}

static uint32_t sample_ref(const vl_voxels *v, const int64_t p[3], int q8)
{
    size_t ix = (size_t)(p[0] >> 32), iy = (size_t)(p[1] >> 32), iz = (size_t)(p[2] >> 32);
    size_t i = ix + iy * v->stride_y + iz * v->stride_z, sy = v->stride_y, sz = v->stride_z;
    int32_t a[4], b[4];
    for (int k = 0; k < 4; k++) { /* rows (x, y), (x + 1, y), (x, y + 1), (x + 1, y + 1) */
        size_t at = i + (k & 1) + (k >> 1) * sy;
        a[k] = (int32_t)vl_voxels_q16(v, at);
        b[k] = (int32_t)vl_voxels_q16(v, at + sz);
    }
    int32_t w[3];
    for (int k = 0; k < 3; k++)
        w[k] = q8 ? (int32_t)(((uint64_t)p[k] >> 24) & 0xff)
                  : (int32_t)(((uint64_t)p[k] >> VL_WEIGHT_SHIFT) & 0x7fff);
    int32_t a0 = (int32_t)lerp_ref(a[0], a[1], w[0], q8),
            a1 = (int32_t)lerp_ref(a[2], a[3], w[0], q8);
    int32_t b0 = (int32_t)lerp_ref(b[0], b[1], w[0], q8),
            b1 = (int32_t)lerp_ref(b[2], b[3], w[0], q8);
    return lerp_ref((int32_t)lerp_ref(a0, a1, w[1], q8), (int32_t)lerp_ref(b0, b1, w[1], q8), w[2],
                    q8);
}

static uint64_t rng = 0x9e3779b97f4a7c15u;
static uint64_t next_random(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return rng;
}

/* A padded position on axis a whose trilinear reads stay inside, [0, dims + 1), and
 * where the axis allows it such that the chunk along d stays inside too; its fraction
 * is sometimes 0 (weight 0) or all ones (the largest weight, 0x7fff or 0xff). */
static int64_t random_pos(const vl_voxels *v, int a, int64_t d, int keep_inside)
{
    int64_t span = (int64_t)(v->dims[a] + 1) << 32, reach = (VL_CHUNK - 1) * d;
    int64_t lo = 0, hi = span;
    if (keep_inside && (reach < 0 ? -reach : reach) < span) {
        lo = reach < 0 ? -reach : 0;
        hi = reach > 0 ? span - reach : span;
    }
    int64_t pos = lo + (int64_t)(next_random() % (uint64_t)(hi - lo));
    switch (next_random() % 4) {
    case 0:
        pos &= ~(int64_t)0xffffffff;
        break;
    case 1:
        pos |= 0xffffffff;
        break;
    }
    return pos < lo ? pos + ((int64_t)1 << 32) : pos >= hi ? pos - ((int64_t)1 << 32) : pos;
}

/* Compares the chunk from p along d (shared table and computed offsets) with the
 * reference on the samples that lie inside; returns how many were compared. */
static int compare_chunk(const vl_voxels *v, const int64_t p[3], const int64_t d[3], int q8)
{
    vl_chunk_steps steps;
    vl_chunk_steps_set(&steps, d, v->stride_y, v->stride_z);
    int inside = 0;
    uint32_t want[VL_CHUNK];
    for (int j = 0; j < VL_CHUNK; j++) {
        int ok = 1;
        int64_t pj[3];
        for (int a = 0; a < 3; a++) {
            pj[a] = (int64_t)((uint64_t)p[a] + (uint64_t)j * (uint64_t)d[a]);
            ok &= pj[a] >= 0 && pj[a] < ((int64_t)(v->dims[a] + 1) << 32);
        }
        if (!ok)
            break;
        want[j] = sample_ref(v, pj, q8);
        inside++;
    }
    for (int shared = 0; shared < 2; shared++) {
        uint32_t got[VL_CHUNK], top[VL_CHUNK / 8];
        steps.valid = shared;
        vl_sample_chunk_fn *fn = v->u8 ? (q8 ? vl_neon_sample_chunk_q8_bytes
                                             : vl_neon_sample_chunk_q15_bytes)
                                       : (q8 ? vl_neon_sample_chunk_q8 : vl_neon_sample_chunk_q15);
        fn(v, p, d, &steps, got, top);
        for (int j = 0; j < inside; j++)
            if (got[j] != want[j]) {
                fprintf(stderr, "sample %d (%s, %s offsets) is %u, scalar %u\n", j,
                        q8 ? "Q8" : "Q15", shared ? "table" : "computed", got[j], want[j]);
                vl_test_failures++;
                break;
            }
        /* top is the largest of each eight, exactly when all eight are the ray's */
        for (int h = 0; h < VL_CHUNK / 8; h++) {
            uint32_t m = 0;
            for (int j = 8 * h; j < 8 * h + 8 && j < inside; j++)
                m = want[j] > m ? want[j] : m;
            CHECK(inside >= 8 * h + 8 ? top[h] == m : top[h] >= m);
        }
    }
    return inside;
}

/* bytes: an 8-bit volume (one byte a voxel, read by the _bytes samplers) */
static void check_chunks(const uint32_t dims[3], int pattern, int bytes)
{
    size_t n = (size_t)dims[0] * dims[1] * dims[2];
    uint16_t *data = malloc(n * sizeof *data);
    uint8_t *data8 = malloc(n);
    for (size_t i = 0; i < n; i++) { /* 0: random, 1: 0 and the largest (the largest steps) */
        data[i] = pattern ? (uint16_t)((i + i / dims[0]) % 2 ? 65535 : 0) : (uint16_t)next_random();
        data8[i] = (uint8_t)(data[i] >> 8);
    }
    vl_volume *vol = NULL;
    const double spacing[3] = {1, 1, 1};
    CHECK(vl_volume_create(&vol, dims, spacing,
                           bytes ? vl_value_map_for_range(VL_U8, 0, 255)
                                 : vl_value_map_for_range(VL_U16, 0, 65535)) == 0);
    CHECK(vl_volume_put_all(vol, bytes ? (const void *)data8 : (const void *)data,
                            bytes ? VL_U8 : VL_U16) == 0);
    vl_voxels v = vl_volume_voxels(vol);
    CHECK(bytes ? v.u8 != NULL && v.q16 == NULL : v.q16 != NULL && v.u8 == NULL);
    long compared = 0, full = 0;
    for (int trial = 0; trial < 4000; trial++) {
        int64_t p[3], d[3];
        for (int a = 0; a < 3; a++) {
            /* steps from 0 to about a twelfth of the axis (1.5 voxels at most) either way,
             * some exactly 0 or a whole voxel */
            uint64_t r = next_random(), most = ((uint64_t)(v.dims[a] + 1) << 32) / 12;
            most = most < 3ull << 31 ? most : 3ull << 31;
            d[a] = r % 7 == 0 ? 0 : r % 7 == 1 ? (int64_t)1 << 32 : (int64_t)(r % most);
            if (next_random() & 1)
                d[a] = -d[a];
            p[a] = random_pos(&v, a, d[a], trial % 4 != 0);
        }
        int q8 = trial & 1;
        int inside = compare_chunk(&v, p, d, q8);
        compared += inside;
        full += inside == VL_CHUNK;
    }
    /* the comparisons must be of real samples: most chunks lie wholly inside */
    printf("volume %ux%ux%u: %ld samples compared, %ld whole chunks\n", dims[0], dims[1], dims[2],
           compared, full);
    CHECK(compared > 4000L * VL_CHUNK / 4);
    CHECK(full > 800);
    vl_volume_destroy(vol);
    free(data);
    free(data8);
}

/* Whole frames: the SIMD path (NEON here) against the scalar one, every preset, both
 * projections, a 16-bit volume and an 8-bit one. */
static void check_frames(int u16)
{
    enum { W = 37, H = 29 };
    const uint32_t dims[3] = {23, 19, 27};
    const double spacing[3] = {1, 1.5, 1};
    size_t n = (size_t)dims[0] * dims[1] * dims[2];
    uint16_t *data = malloc(n * sizeof *data);
    for (size_t i = 0; i < n; i++) {
        uint32_t x = (uint32_t)(i % dims[0]), y = (uint32_t)(i / dims[0] % dims[1]);
        uint32_t z = (uint32_t)(i / dims[0] / dims[1]);
        uint32_t smooth = (x * 2800 + y * 1900 + z * 1300) % 65536;
        data[i] = u16 ? (uint16_t)(smooth ^ (next_random() & 0x3ff))
                      : (uint16_t)((smooth >> 8) & 0xff);
    }
    vl_volume *vol = NULL;
    double hi = u16 ? 65535 : 255;
    CHECK(vl_volume_create(&vol, dims, spacing,
                           vl_value_map_for_range(u16 ? VL_U16 : VL_U8, 0, hi)) == 0);
    if (u16) {
        CHECK(vl_volume_put_all(vol, data, VL_U16) == 0);
    } else {
        uint8_t *bytes = malloc(n);
        for (size_t i = 0; i < n; i++)
            bytes[i] = (uint8_t)data[i];
        CHECK(vl_volume_put_all(vol, bytes, VL_U8) == 0);
        free(bytes);
    }
    vl_renderer *r = NULL;
    CHECK(vl_renderer_create(&r, vol, W, H) == 0);
    static float base[W * H * 3], img[W * H * 3];
    vl_scene s;
    vl_scene_defaults(&s);
    s.render.width = W;
    s.render.height = H;
    s.render.step_vox = 0.43;
    s.render.tile = 16;
    s.render.threads = 1;
    s.transfer.n_points = 3;
    s.transfer.points[0] = (vl_tf_point){0, 0, 0, 0, 0};
    s.transfer.points[1] = (vl_tf_point){hi * 0.4, 0.9, 0.3, 0.1, 0.05};
    s.transfer.points[2] = (vl_tf_point){hi, 0.2, 0.8, 1, 0.4};
    int lit = 0;
    for (int cam = 0; cam < 2; cam++)
        for (int prec = 0; prec < 3; prec++) {
            s.camera.projection = cam ? VL_PERSPECTIVE : VL_ORTHOGRAPHIC;
            s.camera.azimuth_deg = 31 + 50 * cam;
            s.camera.elevation_deg = -17;
            s.render.precision = (vl_precision)prec;
            s.render.simd = 0;
            uint64_t taken_scalar = render_frame(r, &s, base);
            s.render.simd = 1;
            uint64_t taken_simd = render_frame(r, &s, img);
            if (memcmp(base, img, sizeof img) || taken_scalar != taken_simd) {
                fprintf(stderr, "frame differs: %s volume, camera %d, precision %d\n",
                        u16 ? "16-bit" : "8-bit", cam, prec);
                vl_test_failures++;
            }
            for (size_t i = 0; i < W * H * 3; i++)
                lit += base[i] > 0.02f;
        }
    CHECK(lit > 6 * W * H); /* pictures, not blanks: most of 6 frames' pixels are lit */
    vl_renderer_destroy(r);
    vl_volume_destroy(vol);
    free(data);
}

int main(void)
{
#if defined(__arm__)
    /* the program's part: what the kernel says the CPU has */
    vl_neon_set_available((getauxval(AT_HWCAP) & HWCAP_ARM_NEON) != 0);
#endif
    printf("NEON sample path on this CPU: %s\n", vl_neon_available() ? "yes" : "no");
    CHECK(vl_neon_available()); /* else nothing here would test it */
    if (!vl_neon_available())
        TEST_DONE();
    const uint32_t small[3] = {5, 4, 6}, odd[3] = {37, 23, 19};
    for (int bytes = 0; bytes < 2; bytes++) {
        check_chunks(small, 0, bytes);
        check_chunks(small, 1, bytes);
        check_chunks(odd, 0, bytes);
        check_chunks(odd, 1, bytes);
    }
    check_frames(1);
    check_frames(0);
    TEST_DONE();
}
