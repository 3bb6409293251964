/*
 * Bit-exact across architectures: fixed scenes at every preset, every output format and
 * the float image, hashed (64-bit FNV-1a of the bytes) and compared with hashes.txt.
 * The file is generated on x86-64 and must pass unchanged on armhf and aarch64:
 *   <build>/test_num_hashes --write <source>/tests/numerics/hashes.txt
 * (regenerate after any intended change of the renderer's pixels).
 */
#include "num_util.h"

#define MAX_W 40
#define MAX_H 32
#define MAX_LINES 512
#define DIAG_EL_HASH 35.26438968275465

static uint64_t fnv1a(const void *p, size_t n)
{
    const uint8_t *b = p;
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < n; i++) {
        h ^= b[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

typedef struct {
    char key[96];
    uint64_t hash;
} entry;

static entry got[MAX_LINES];
static int n_got;

static void add(const char *scene, int preset, const char *output, const void *bytes, size_t n)
{
    if (n_got >= MAX_LINES)
        return;
    snprintf(got[n_got].key, sizeof got[n_got].key, "%s %s %s", scene, num_preset_name(preset),
             output);
    got[n_got].hash = fnv1a(bytes, n);
    n_got++;
}

static uint8_t *random_bytes(size_t n, uint64_t seed)
{
    uint8_t *d = malloc(n);
    for (size_t i = 0; i < n; i++)
        d[i] = (uint8_t)(num_rand(&seed) >> 56);
    return d;
}

/* Renders one scene at every preset and hashes float, grey8, rgb888, rgb565, xrgb8888. */
static void hash_scene(const char *name, const vl_volume *v, vl_scene s)
{
    static float fl[MAX_W * MAX_H * 3];
    static uint8_t px[MAX_W * MAX_H * 4];
    const vl_format formats[] = {VL_GREY8, VL_RGB888, VL_RGB565, VL_XRGB8888};
    for (int p = 0; p < NUM_PRESETS; p++) {
        s.render.precision = num_preset(p);
        vl_renderer *r = NULL;
        CHECK(vl_renderer_create(&r, v, s.render.width, s.render.height) == 0);
        CHECK(vl_renderer_prepare(r, &s) == 0);
        for (uint32_t t = 0; t < vl_renderer_tile_count(r); t++)
            vl_renderer_render_tile(r, t);
        size_t n = (size_t)s.render.width * s.render.height;
        vl_renderer_read_float(r, fl);
        add(name, p, "float", fl, n * 3 * sizeof *fl);
        for (int f = 0; f < 4; f++) {
            size_t bpp = vl_format_bytes_per_pixel(formats[f]);
            vl_renderer_read_pixels(r, formats[f], px, s.render.width * bpp);
            add(name, p, vl_format_name(formats[f]), px, n * bpp);
        }
        vl_renderer_destroy(r);
    }
}

static void scenes(void)
{
    vl_scene s;
    /* 1: homogeneous cube, axis view, nearest */
    {
        const uint32_t dims[3] = {8, 8, 8};
        const double sp[3] = {1, 1, 1};
        uint8_t d[512];
        memset(d, 100, sizeof d);
        vl_volume *v = num_volume(dims, sp, vl_value_map_for_type(VL_U8), d, VL_U8);
        num_scene(&s, 24, 24, 2);
        s.render.interpolation = VL_NEAREST;
        s.render.background[2] = 0.3;
        s.transfer.n_points = 1;
        s.transfer.points[0] = (vl_tf_point){100, 0.9, 0.5, 0.2, 0.3};
        hash_scene("cube_axis", v, s);
        vl_volume_destroy(v);
    }
    /* 2, 3, 4: random u8, trilinear oblique; perspective dithered; back to front on the diagonal */
    {
        const uint32_t dims[3] = {12, 10, 9};
        const double sp[3] = {1, 1.5, 0.75};
        uint8_t *d = random_bytes(12 * 10 * 9, 42);
        vl_volume *v = num_volume(dims, sp, vl_value_map_for_type(VL_U8), d, VL_U8);
        num_scene(&s, 32, 24, 2);
        s.camera.azimuth_deg = 33;
        s.camera.elevation_deg = -21;
        s.render.step_vox = 0.37;
        s.transfer.n_points = 3;
        s.transfer.points[0] = (vl_tf_point){0, 0, 0, 1, 0};
        s.transfer.points[1] = (vl_tf_point){128, 1, 0.5, 0, 0.2};
        s.transfer.points[2] = (vl_tf_point){255, 1, 1, 1, 0.6};
        hash_scene("random_oblique", v, s);
        s.camera.projection = VL_PERSPECTIVE;
        s.camera.azimuth_deg = 20;
        s.camera.elevation_deg = 35;
        s.render.dither = 1;
        s.render.termination = 0.002;
        hash_scene("random_perspective_dither", v, s);
        s.camera.projection = VL_ORTHOGRAPHIC;
        s.camera.azimuth_deg = 45;
        s.camera.elevation_deg = DIAG_EL_HASH;
        s.render.dither = 0;
        s.render.order = VL_BACK_TO_FRONT;
        s.render.interpolation = VL_NEAREST;
        hash_scene("random_diagonal_btf", v, s);
        vl_volume_destroy(v);
        free(d);
    }
    /* 5: CT int16, perspective with the eye inside */
    {
        const uint32_t dims[3] = {10, 9, 8};
        const double sp[3] = {0.7, 0.7, 1.25};
        int16_t d[720];
        uint64_t seed = 5;
        for (int i = 0; i < 720; i++)
            d[i] = (int16_t)(-1024 + (int)(num_rand(&seed) % 4096));
        vl_volume *v = num_volume(dims, sp, vl_value_map_for_range(VL_S16, -1024, 3071), d, VL_S16);
        num_scene(&s, 24, 20, 2);
        s.camera.projection = VL_PERSPECTIVE;
        s.camera.distance_fit = 0;
        s.camera.distance = 0;
        s.camera.fov_deg = 90;
        s.camera.azimuth_deg = 200;
        s.camera.elevation_deg = 10;
        s.transfer.n_points = 4;
        s.transfer.points[0] = (vl_tf_point){-1000, 0, 0, 0, 0};
        s.transfer.points[1] = (vl_tf_point){-100, 0.9, 0.7, 0.4, 0.05};
        s.transfer.points[2] = (vl_tf_point){300, 1, 0.9, 0.8, 0.3};
        s.transfer.points[3] = (vl_tf_point){3071, 1, 1, 1, 0.9};
        hash_scene("ct_eye_inside", v, s);
        vl_volume_destroy(v);
    }
    /* 6: tiny opacity through 1024 voxels at step 1/8 */
    {
        const uint32_t dims[3] = {4, 4, 1024};
        const double sp[3] = {1, 1, 1};
        uint8_t *d = malloc(4 * 4 * 1024);
        memset(d, 100, 4 * 4 * 1024);
        vl_volume *v = num_volume(dims, sp, vl_value_map_for_type(VL_U8), d, VL_U8);
        num_scene(&s, 8, 8, 2);
        s.camera.pixel_size_fit = 0;
        s.camera.pixel_size_vox = 0.5;
        s.render.step_vox = 0.125;
        s.transfer.n_points = 1;
        s.transfer.points[0] = (vl_tf_point){100, 1, 1, 1, 1e-5};
        hash_scene("tiny_opacity", v, s);
        vl_volume_destroy(v);
        free(d);
    }
    /* 7: saturating colour before a white background, u16 full range */
    {
        const uint32_t dims[3] = {9, 9, 9};
        const double sp[3] = {1, 1, 1};
        uint16_t d[729];
        uint64_t seed = 9;
        for (int i = 0; i < 729; i++)
            d[i] = (uint16_t)(num_rand(&seed) >> 48);
        vl_volume *v = num_volume(dims, sp, vl_value_map_for_type(VL_U16), d, VL_U16);
        num_scene(&s, 20, 20, 2);
        s.camera.azimuth_deg = 30;
        s.camera.elevation_deg = 20;
        s.render.background[0] = s.render.background[1] = s.render.background[2] = 1;
        s.transfer.n_points = 3;
        s.transfer.points[0] = (vl_tf_point){0, 1, 1, 1, 0.5};
        s.transfer.points[1] = (vl_tf_point){65000, 1, 1, 1, 0.999999};
        s.transfer.points[2] = (vl_tf_point){65535, 1, 1, 1, 1};
        hash_scene("saturation_u16", v, s);
        vl_volume_destroy(v);
    }
    /* 8: extreme aspect 256 x 1 x 3, spacing 1 0.01 100 */
    {
        const uint32_t dims[3] = {256, 1, 3};
        const double sp[3] = {1, 0.01, 100};
        uint8_t *d = random_bytes(768, 8);
        vl_volume *v = num_volume(dims, sp, vl_value_map_for_type(VL_U8), d, VL_U8);
        num_scene(&s, 17, 17, 2);
        s.camera.azimuth_deg = 30;
        s.camera.elevation_deg = 20;
        s.render.step_vox = 4;
        s.transfer.n_points = 2;
        s.transfer.points[0] = (vl_tf_point){0, 0, 0.5, 1, 1e-5};
        s.transfer.points[1] = (vl_tf_point){255, 1, 0.5, 0, 2e-4};
        hash_scene("extreme_aspect", v, s);
        vl_volume_destroy(v);
        free(d);
    }
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--write") == 0) {
        scenes();
        FILE *f = fopen(argv[2], "w");
        if (!f) {
            perror(argv[2]);
            return 2;
        }
        fprintf(
            f,
            "# 64-bit FNV-1a of every image of tests/numerics/test_num_hashes.c, made on x86-64;\n"
            "# armhf and aarch64 must give the same bits. Regenerate after an intended change:\n"
            "#   <build>/test_num_hashes --write <source>/tests/numerics/hashes.txt\n"
            "# scene preset output hash\n");
        for (int i = 0; i < n_got; i++)
            fprintf(f, "%s %016llx\n", got[i].key, (unsigned long long)got[i].hash);
        fclose(f);
        printf("wrote %d hashes to %s\n", n_got, argv[2]);
        return vl_test_failures ? 1 : 0;
    }
    if (argc != 2) {
        fprintf(stderr, "usage: %s HASHES.txt | --write HASHES.txt\n", argv[0]);
        return 2;
    }
    FILE *f = fopen(argv[1], "r");
    if (!f) {
        perror(argv[1]);
        return 2;
    }
    scenes();
    char line[256];
    int matched = 0, expected = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#' || line[0] == '\n')
            continue;
        char scene[64], preset[16], output[16];
        unsigned long long want;
        if (sscanf(line, "%63s %15s %15s %llx", scene, preset, output, &want) != 4) {
            fprintf(stderr, "bad line in %s: %s", argv[1], line);
            vl_test_failures++;
            continue;
        }
        char key[96];
        snprintf(key, sizeof key, "%s %s %s", scene, preset, output);
        expected++;
        int found = 0;
        for (int i = 0; i < n_got; i++)
            if (strcmp(got[i].key, key) == 0) {
                found = 1;
                if (got[i].hash == want) {
                    matched++;
                } else {
                    fprintf(stderr, "MISMATCH %s: got %016llx want %016llx\n", key,
                            (unsigned long long)got[i].hash, want);
                    vl_test_failures++;
                }
            }
        if (!found) {
            fprintf(stderr, "no image %s\n", key);
            vl_test_failures++;
        }
    }
    fclose(f);
    CHECK(expected == n_got);
    printf("hashes: %d of %d images match %s\n", matched, n_got, argv[1]);
    TEST_DONE();
}
