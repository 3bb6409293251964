/* Scene parsing: every key lands in its field, defaults hold, comments and spacing are free. */
#include <math.h>
#include "scene_check.h"

static const char full_scene[] = "# a scene that sets every key\n"
                                 "[volume]\n"
                                 "file = data/head 1.raw\n"
                                 "dims = 256 128 64\n"
                                 "type = uint16\n"
                                 "endian = big\n"
                                 "spacing = 0.5 0.5 1.25\n"
                                 "byte_skip = 4096\n"
                                 "\n"
                                 "[transfer]\n"
                                 "unit = 2.5\n"
                                 "point = 0 0 0 0 0\n"
                                 "point = 100 1 0.5 0.25 0.125\n"
                                 "point = 100 0 1 0 1\n"
                                 "point = 4095.5 1 1 1 1\n"
                                 "\n"
                                 "[camera]\n"
                                 "projection = perspective\n"
                                 "azimuth = -30\n"
                                 "elevation = 400\n"
                                 "distance = 512.5\n"
                                 "fov = 45\n"
                                 "pixel_size = 0.75\n"
                                 "\n"
                                 "[render]\n"
                                 "width = 640\n"
                                 "height = 480\n"
                                 "step = 0.25\n"
                                 "interpolation = nearest\n"
                                 "order = back-to-front\n"
                                 "termination = 0.01\n"
                                 "tile = 64\n"
                                 "threads = 4\n"
                                 "format = rgb565\n"
                                 "dither = yes\n"
                                 "background = 0.1 0.2 1\n";

static void test_every_key(void)
{
    vl_scene s;
    vl_err err;
    int rc = parse_str(full_scene, &s, &err);
    CHECK(rc == 0);
    if (rc) {
        fprintf(stderr, "  %s\n", err.msg);
        return;
    }
    CHECK(strcmp(s.volume.file, "data/head 1.raw") == 0);
    CHECK(s.volume.has_dims && s.volume.dims[0] == 256 && s.volume.dims[1] == 128 &&
          s.volume.dims[2] == 64);
    CHECK(s.volume.has_type && s.volume.type == VL_U16);
    CHECK(s.volume.endian == VL_ENDIAN_BIG);
    CHECK(s.volume.has_spacing);
    CHECK_EQ_DBL(s.volume.spacing[0], 0.5);
    CHECK_EQ_DBL(s.volume.spacing[2], 1.25);
    CHECK(s.volume.byte_skip == 4096);

    CHECK_EQ_DBL(s.transfer.unit_vox, 2.5);
    CHECK(s.transfer.n_points == 4);
    CHECK_EQ_DBL(s.transfer.points[1].value, 100);
    CHECK_EQ_DBL(s.transfer.points[1].r, 1);
    CHECK_EQ_DBL(s.transfer.points[1].g, 0.5);
    CHECK_EQ_DBL(s.transfer.points[1].b, 0.25);
    CHECK_EQ_DBL(s.transfer.points[1].opacity, 0.125);
    CHECK_EQ_DBL(s.transfer.points[2].value, 100); /* a step: equal values kept in order */
    CHECK_EQ_DBL(s.transfer.points[2].g, 1);
    CHECK_EQ_DBL(s.transfer.points[3].value, 4095.5);

    CHECK(s.camera.projection == VL_PERSPECTIVE);
    CHECK_EQ_DBL(s.camera.azimuth_deg, -30);
    CHECK_EQ_DBL(s.camera.elevation_deg, 400);
    CHECK(s.camera.distance_fit == 0);
    CHECK_EQ_DBL(s.camera.distance, 512.5);
    CHECK_EQ_DBL(s.camera.fov_deg, 45);
    CHECK(s.camera.pixel_size_fit == 0);
    CHECK_EQ_DBL(s.camera.pixel_size_vox, 0.75);

    CHECK(s.render.width == 640 && s.render.height == 480);
    CHECK_EQ_DBL(s.render.step_vox, 0.25);
    CHECK(s.render.interpolation == VL_NEAREST);
    CHECK(s.render.order == VL_BACK_TO_FRONT);
    CHECK_EQ_DBL(s.render.termination, 0.01);
    CHECK(s.render.tile == 64 && s.render.threads == 4);
    CHECK(s.render.format == VL_RGB565);
    CHECK(s.render.dither == 1);
    CHECK_EQ_DBL(s.render.background[0], 0.1);
    CHECK_EQ_DBL(s.render.background[1], 0.2);
    CHECK_EQ_DBL(s.render.background[2], 1);
}

static void test_defaults(void)
{
    vl_scene s, d;
    vl_err err;
    memset(&s, 0x5a, sizeof s); /* parsing must not depend on what *out held */
    CHECK(parse_str("", &s, &err) == 0);
    vl_scene_defaults(&d);
    CHECK(memcmp(&s, &d, sizeof s) == 0);
    CHECK(s.volume.file[0] == '\0' && !s.volume.has_dims && !s.volume.has_type &&
          !s.volume.has_spacing);
    CHECK(s.volume.endian == VL_ENDIAN_LITTLE);
    CHECK_EQ_DBL(s.volume.spacing[1], 1);
    CHECK(s.transfer.n_points == 0);
    CHECK_EQ_DBL(s.transfer.unit_vox, 1);
    CHECK(s.camera.projection == VL_ORTHOGRAPHIC && s.camera.distance_fit &&
          s.camera.pixel_size_fit);
    CHECK_EQ_DBL(s.camera.fov_deg, 30);
    CHECK(s.render.width == 256 && s.render.height == 256 && s.render.tile == 32);
    CHECK_EQ_DBL(s.render.step_vox, 0.125);
    CHECK_EQ_DBL(s.render.termination, 0.002);
    CHECK(s.render.format == VL_RGB888 && s.render.dither == 0);

    /* Sections with no keys, repeated sections: still the defaults. */
    CHECK(parse_str("[volume]\n[transfer]\n[camera]\n[render]\n[render]\n", &s, &err) == 0);
    CHECK(memcmp(&s, &d, sizeof s) == 0);
    /* Only comments and blank lines. */
    CHECK(parse_str("# nothing\n\n   \t\n#[render]\n", &s, &err) == 0);
    CHECK(memcmp(&s, &d, sizeof s) == 0);
}

static void test_comments_and_whitespace(void)
{
    vl_scene s;
    vl_err err;
    const char *text = "\xEF\xBB\xBF# leading byte order mark is skipped\r\n"
                       "   [ render ]   # trailing comment on a header\r\n"
                       "\twidth=100\r\n"
                       "height   =   50    # trailing comment\n"
                       "  step = 0.125#x\n"; /* no space before '#': not a comment */
    CHECK(parse_str(text, &s, &err) < 0);    /* "0.125#x" is trailing garbage */
    CHECK(strstr(err.msg, "t.scene:5: [render] step: '0.125#x' is not a number") != NULL);

    text = "\xEF\xBB\xBF# leading byte order mark is skipped\r\n"
           "   [ render ]   # trailing comment on a header\r\n"
           "\twidth=100\r\n"
           "height   =   50    # trailing comment\n"
           "  step = 0.125\t# tab before the comment\n"
           "background = 0.5   0.25\t1\n"
           "[volume]\n"
           "file = dir#1/v.raw   # '#' inside a path is kept\n"
           "type = unsigned   short\n"
           "[camera]\n"
           "distance = fit\n"
           "pixel_size=fit"; /* no final newline */
    int rc = parse_str(text, &s, &err);
    CHECK(rc == 0);
    if (rc)
        fprintf(stderr, "  %s\n", err.msg);
    CHECK(s.render.width == 100 && s.render.height == 50);
    CHECK_EQ_DBL(s.render.step_vox, 0.125);
    CHECK_EQ_DBL(s.render.background[1], 0.25);
    CHECK(strcmp(s.volume.file, "dir#1/v.raw") == 0);
    CHECK(s.volume.type == VL_U16);
    CHECK(s.camera.distance_fit == 1 && s.camera.distance == 0);
    CHECK(s.camera.pixel_size_fit == 1 && s.camera.pixel_size_vox == 0);
}

static void test_value_spellings(void)
{
    static const struct {
        const char *text;
        int dither;
    } dithers[] = {
        {"0", 0}, {"1", 1}, {"on", 1}, {"off", 0}, {"true", 1}, {"false", 0}, {"yes", 1}, {"no", 0},
    };
    static const struct {
        const char *text;
        vl_sample_type type;
    } types[] = {
        {"uint8", VL_U8},   {"int8", VL_S8},   {"uint16", VL_U16},  {"int16", VL_S16},
        {"uint32", VL_U32}, {"int32", VL_S32}, {"float32", VL_F32}, {"float64", VL_F64},
        {"uchar", VL_U8},   {"short", VL_S16}, {"double", VL_F64},  {"unsigned int", VL_U32},
    };
    static const struct {
        const char *text;
        vl_format format;
    } formats[] = {
        {"grey8", VL_GREY8},
        {"rgb888", VL_RGB888},
        {"rgb565", VL_RGB565},
        {"xrgb8888", VL_XRGB8888},
    };
    char text[256];
    vl_scene s;
    vl_err err;

    for (size_t i = 0; i < sizeof dithers / sizeof dithers[0]; i++) {
        snprintf(text, sizeof text, "[render]\ndither = %s\n", dithers[i].text);
        CHECK(parse_str(text, &s, &err) == 0 && s.render.dither == dithers[i].dither);
    }
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++) {
        snprintf(text, sizeof text, "[volume]\ntype = %s\n", types[i].text);
        CHECK(parse_str(text, &s, &err) == 0 && s.volume.type == types[i].type);
    }
    for (size_t i = 0; i < sizeof formats / sizeof formats[0]; i++) {
        snprintf(text, sizeof text, "[render]\nformat = %s\n", formats[i].text);
        CHECK(parse_str(text, &s, &err) == 0 && s.render.format == formats[i].format);
    }
    /* simd: a switch, or avx2 (SIMD at 8 lanes at most) */
    CHECK(parse_str("[render]\nsimd = avx2 # no AVX-512\n", &s, &err) == 0 &&
          s.render.simd == VL_SIMD_AVX2);
    CHECK(parse_str("[render]\nsimd = off\n", &s, &err) == 0 && s.render.simd == 0);
    CHECK(parse_str("[render]\nsimd = on\n", &s, &err) == 0 && s.render.simd == 1);
    CHECK(parse_str("[render]\nsimd = avx512\n", &s, &err) != 0);
    /* Number spellings: signs, exponents, no leading digit. */
    CHECK(parse_str("[camera]\nazimuth = +1.5e2\nelevation = -.5\n", &s, &err) == 0);
    CHECK_EQ_DBL(s.camera.azimuth_deg, 150);
    CHECK_EQ_DBL(s.camera.elevation_deg, -0.5);
    CHECK(parse_str("[camera]\ndistance = 0\n", &s, &err) == 0 && !s.camera.distance_fit);
    /* Boundary values that are inside the ranges. */
    CHECK(parse_str("[render]\nstep = 0.0009765625\nwidth = 16384\nheight = 1\n"
                    "tile = 4096\nthreads = 256\ntermination = 0\n",
                    &s, &err) == 0);
    CHECK_EQ_DBL(s.render.step_vox, 1.0 / 1024);
    CHECK(parse_str("[render]\nstep = 1024\ntile = 1\nthreads = 0\n"
                    "termination = 0.99999\nbackground = 0 0 0\n",
                    &s, &err) == 0);
    CHECK(parse_str("[volume]\ndims = 1 1 16384\nbyte_skip = 18446744073709551615\n", &s, &err) ==
          0);
    CHECK(s.volume.byte_skip == UINT64_MAX);
    CHECK(parse_str("[camera]\nfov = 179.9\n[transfer]\nunit = 0.0009765625\n", &s, &err) == 0);
    /* the limits of src/vl_limits.h are accepted, just past them refused */
    CHECK(parse_str("[volume]\nspacing = 1e-9 1e9 1\nslope = 1e30\nintercept = -1e38\n"
                    "[camera]\nazimuth = -1e6\nroll = 1e6\nfov = 0.001\npixel_size = 1e-6\n"
                    "[transfer]\nunit = 1e6\npoint = -1e38 0 0 0 0\npoint = 1e38 1 1 1 1\n",
                    &s, &err) == 0);
    CHECK(parse_str("[volume]\nspacing = 1 1 1.1e9\n", &s, &err) == VL_ERR_RANGE);
    CHECK(parse_str("[volume]\nslope = 1.1e30\n", &s, &err) == VL_ERR_RANGE);
    CHECK(parse_str("[camera]\nelevation = 1.01e6\n", &s, &err) == VL_ERR_RANGE);
    CHECK(parse_str("[camera]\nfov = 0.0009\n", &s, &err) == VL_ERR_RANGE);
    CHECK(parse_str("[transfer]\nunit = 0.0009\n", &s, &err) == VL_ERR_RANGE);
    CHECK(parse_str("[transfer]\npoint = 1.1e38 0 0 0 0\n", &s, &err) == VL_ERR_RANGE);
}

static void test_max_points(void)
{
    static char text[VL_TF_MAX_POINTS * 32 + 64];
    size_t n = (size_t)snprintf(text, sizeof text, "[transfer]\n");
    for (int i = 0; i < VL_TF_MAX_POINTS; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, "point = %d 0 0 0 0.5\n", i);
    vl_scene s;
    vl_err err;
    CHECK(parse_str(text, &s, &err) == 0);
    CHECK(s.transfer.n_points == VL_TF_MAX_POINTS);
    CHECK_EQ_DBL(s.transfer.points[VL_TF_MAX_POINTS - 1].value, VL_TF_MAX_POINTS - 1);
}

int main(void)
{
    test_every_key();
    test_defaults();
    test_comments_and_whitespace();
    test_value_spellings();
    test_max_points();
    return check_done("scene_parse");
}
