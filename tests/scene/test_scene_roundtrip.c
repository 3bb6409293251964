/* Writing a scene and reading it back gives the identical struct, for many random scenes. */
#include <math.h>
#include <stdlib.h>
#include "scene_check.h"

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;

static uint64_t rnd(void)
{
    /* xorshift64*: deterministic across platforms */
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 2685821657736338717ull;
}

static double rnd_unit(void)
{
    return (double)(rnd() >> 11) / 9007199254740992.0; /* [0, 1), all 53 bits used */
}

static uint32_t rnd_in(uint32_t lo, uint32_t hi)
{
    return lo + (uint32_t)(rnd() % ((uint64_t)hi - lo + 1));
}

/* A value in [0, 1] that is often an exact edge and otherwise awkward in decimal. */
static double rnd_01(void)
{
    switch (rnd() % 4) {
    case 0:
        return 0;
    case 1:
        return 1;
    default:
        return rnd_unit();
    }
}

static void random_scene(vl_scene *s)
{
    vl_scene_defaults(s);
    if (rnd() % 2)
        snprintf(s->volume.file, sizeof s->volume.file, "dir %u/vol#%u.raw",
                 (unsigned)rnd_in(0, 99), (unsigned)rnd_in(0, 9));
    if ((s->volume.has_dims = (int)(rnd() % 2)))
        for (int i = 0; i < 3; i++)
            s->volume.dims[i] = rnd_in(1, 16384);
    if ((s->volume.has_type = (int)(rnd() % 2)))
        s->volume.type = (vl_sample_type)rnd_in(0, VL_TYPE_COUNT - 1);
    s->volume.endian = rnd() % 2 ? VL_ENDIAN_BIG : VL_ENDIAN_LITTLE;
    if ((s->volume.has_spacing = (int)(rnd() % 2)))
        for (int i = 0; i < 3; i++)
            s->volume.spacing[i] = 1e-3 + rnd_unit() * 10;
    s->volume.byte_skip = rnd() % 3 ? rnd() : 0;

    s->transfer.unit_vox = 1e-3 + rnd_unit() * 100;
    s->transfer.n_points = (int)rnd_in(0, VL_TF_MAX_POINTS);
    double v = -1000 + rnd_unit() * 100;
    for (int i = 0; i < s->transfer.n_points; i++) {
        if (rnd() % 8) /* sometimes an equal value: a step */
            v += rnd_unit() * 50;
        vl_tf_point *p = &s->transfer.points[i];
        p->value = v;
        p->r = rnd_01();
        p->g = rnd_01();
        p->b = rnd_01();
        p->opacity = rnd_01();
    }

    s->camera.projection = rnd() % 2 ? VL_PERSPECTIVE : VL_ORTHOGRAPHIC;
    s->camera.azimuth_deg = (rnd_unit() - 0.5) * 1e4;
    s->camera.elevation_deg = rnd() % 5 ? (rnd_unit() - 0.5) * 360 : -0.0;
    if (!(s->camera.distance_fit = (int)(rnd() % 2)))
        s->camera.distance = rnd() % 5 ? rnd_unit() * 1e6 : 0;
    s->camera.fov_deg = 1e-9 + rnd_unit() * 179.9;
    if (!(s->camera.pixel_size_fit = (int)(rnd() % 2)))
        s->camera.pixel_size_vox = 1e-6 + rnd_unit() * 1e3;

    s->render.width = rnd_in(1, 16384);
    s->render.height = rnd_in(1, 16384);
    s->render.step_vox = 1.0 / 1024 + rnd_unit() * (1024 - 1.0 / 1024);
    s->render.interpolation = rnd() % 2 ? VL_NEAREST : VL_TRILINEAR;
    s->render.order = rnd() % 2 ? VL_BACK_TO_FRONT : VL_FRONT_TO_BACK;
    s->render.termination = rnd_unit();
    s->render.tile = rnd_in(1, 4096);
    s->render.threads = rnd_in(0, 256);
    s->render.format = (vl_format)rnd_in(0, 3);
    s->render.dither = (int)(rnd() % 2);
    s->render.simd = (int)rnd_in(0, VL_SIMD_AVX2);
    for (int i = 0; i < 3; i++)
        s->render.background[i] = rnd_01();
}

static char text[1 << 17];

static int round_trip(const vl_scene *a, int verbose)
{
    vl_scene b;
    vl_err err;
    int n = vl_scene_format(a, text, sizeof text);
    if (n < 0 || (size_t)n != strlen(text)) {
        fprintf(stderr, "  format returned %d\n", n);
        return 1;
    }
    if (vl_scene_format(a, NULL, 0) != n) {
        fprintf(stderr, "  the size query disagrees with the written length\n");
        return 1;
    }
    if (vl_scene_parse(text, (size_t)n, "rt.scene", &b, &err) != 0) {
        fprintf(stderr, "  %s\n", err.msg);
        return 1;
    }
    if (memcmp(a, &b, sizeof b) != 0) {
        if (verbose)
            fprintf(stderr, "  read back differs; text was:\n%s\n", text);
        return 1;
    }
    return 0;
}

static void test_defaults_round_trip(void)
{
    vl_scene s;
    vl_scene_defaults(&s);
    CHECK(round_trip(&s, 1) == 0);
    /* Every section and key the format knows is written for a full scene. */
    vl_err err;
    CHECK(parse_str("[volume]\nfile = a.raw\ndims = 1 2 3\ntype = int8\nspacing = 1 1 1\n"
                    "[transfer]\npoint = 0 0 0 0 0\n[camera]\ndistance = 5\npixel_size = 2\n",
                    &s, &err) == 0);
    CHECK(vl_scene_format(&s, text, sizeof text) > 0);
    static const char *const lines[] = {
        "[volume]\n",
        "\nfile = a.raw\n",
        "\ndims = 1 2 3\n",
        "\ntype = int8\n",
        "\nendian = little\n",
        "\nspacing = 1 1 1\n",
        "\nbyte_skip = 0\n",
        "[transfer]\n",
        "\nunit = 1\n",
        "\npoint = 0 0 0 0 0\n",
        "[camera]\n",
        "\nprojection = orthographic\n",
        "\nazimuth = 0\n",
        "\nelevation = 0\n",
        "\ndistance = 5\n",
        "\nfov = 30\n",
        "\npixel_size = 2\n",
        "[render]\n",
        "\nwidth = 256\n",
        "\nheight = 256\n",
        "\nstep = 0.125\n",
        "\ninterpolation = trilinear\n",
        "\norder = front-to-back\n",
        "\ntermination = 0.002\n",
        "\ntile = 32\n",
        "\nthreads = 0\n",
        "\nformat = rgb888\n",
        "\ndither = off\n",
        "\nbackground = 0 0 0\n",
    };
    for (size_t i = 0; i < sizeof lines / sizeof lines[0]; i++)
        if (!strstr(text, lines[i])) {
            fprintf(stderr, "  formatted scene lacks '%s'\n", lines[i]);
            check_failures++;
        }
}

static void test_random_round_trips(void)
{
    static vl_scene s;
    int failed = 0;
    for (int i = 0; i < 2000; i++) {
        random_scene(&s);
        if (round_trip(&s, failed == 0)) {
            if (!failed)
                fprintf(stderr, "  random scene %d does not round-trip\n", i);
            failed++;
        }
    }
    CHECK(failed == 0);
}

static void test_format_limits(void)
{
    vl_scene s;
    vl_scene_defaults(&s);
    int n = vl_scene_format(&s, NULL, 0);
    CHECK(n > 0);
    /* One byte short of the NUL: an error, and no overrun (ASan builds check that). */
    char *buf = malloc((size_t)n);
    CHECK(vl_scene_format(&s, buf, (size_t)n) == VL_ERR_RANGE);
    free(buf);
    buf = malloc((size_t)n + 1);
    CHECK(vl_scene_format(&s, buf, (size_t)n + 1) == n);
    free(buf);
    CHECK(vl_scene_format(NULL, text, sizeof text) == VL_ERR_ARG);
    /* Paths the parser could not read back unchanged are refused. */
    static const char *const bad[] = {" lead", "trail ", "a #b", "#a", "line\nbreak"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        vl_scene_defaults(&s);
        strcpy(s.volume.file, bad[i]);
        CHECK(vl_scene_format(&s, text, sizeof text) == VL_ERR_UNSUPPORTED);
    }
}

int main(void)
{
    test_defaults_round_trip();
    test_random_round_trips();
    test_format_limits();
    return check_done("scene_roundtrip");
}
