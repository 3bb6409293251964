/* Scene errors: every class gives a negative code and one line naming file, line and cause. */
#include "scene_check.h"

/* The text must fail with a negative code whose message contains `expect` exactly. */
static void expect_error(const char *text, int code, const char *expect, int line)
{
    vl_scene s, before;
    vl_err err;
    memset(&s, 0x33, sizeof s);
    memcpy(&before, &s, sizeof s);
    int rc = parse_str(text, &s, &err);
    if (rc >= 0 || (code && rc != code) || !strstr(err.msg, expect) || strchr(err.msg, '\n') ||
        memcmp(&s, &before, sizeof s) != 0) {
        fprintf(stderr, "test_scene_errors.c:%d: rc %d (want %d), message '%s', want '%s'%s\n",
                line, rc, code, err.msg, expect,
                memcmp(&s, &before, sizeof s) ? ", and *out was changed" : "");
        check_failures++;
    }
}
#define EXPECT(text, code, msg) expect_error(text, code, msg, __LINE__)

static void test_structure(void)
{
    EXPECT("[render]\nwidth = 10\n[lighting]\n", VL_ERR_FORMAT,
           "t.scene:3: unknown section [lighting]");
    EXPECT("[]\n", VL_ERR_FORMAT, "t.scene:1: unknown section []");
    EXPECT("[render\nwidth = 1\n", VL_ERR_FORMAT, "t.scene:1: malformed section header");
    EXPECT("[render] x\n", VL_ERR_FORMAT, "t.scene:1: malformed section header");
    EXPECT("[Render]\n", VL_ERR_FORMAT, "t.scene:1: unknown section [Render]");
    EXPECT("\n\n[render]\nwidht = 3\n", VL_ERR_FORMAT, "t.scene:4: [render] unknown key 'widht'");
    /* A key valid elsewhere is unknown in the wrong section. */
    EXPECT("[camera]\nwidth = 3\n", VL_ERR_FORMAT, "t.scene:2: [camera] unknown key 'width'");
    /* "points" is for overrides only. */
    EXPECT("[transfer]\npoints = 0 0 0 0 0\n", VL_ERR_FORMAT,
           "t.scene:2: [transfer] unknown key 'points'");
    EXPECT("# header comment\nwidth = 3\n[render]\n", VL_ERR_FORMAT,
           "t.scene:2: key 'width' outside a section");
    EXPECT("[render]\nwidth 3\n", VL_ERR_FORMAT,
           "t.scene:2: expected 'key = value', got 'width 3'");
    EXPECT("[render]\n= 3\n", VL_ERR_FORMAT, "t.scene:2: [render] missing key before '='");
    EXPECT("[render]\nwidth =\n", VL_ERR_FORMAT, "t.scene:2: [render] width: missing value");
    EXPECT("[render]\nwidth =   # only a comment\n", VL_ERR_FORMAT,
           "t.scene:2: [render] width: missing value");
    EXPECT("[render]\nwidth = 10\n\nheight = 5\nwidth = 20\n", VL_ERR_FORMAT,
           "t.scene:5: [render] width: duplicate key (first set on line 2)");
    /* Duplicates are found across repeated section headers too. */
    EXPECT("[camera]\nfov = 10\n[render]\n[camera]\nfov = 20\n", VL_ERR_FORMAT,
           "t.scene:5: [camera] fov: duplicate key (first set on line 2)");
    EXPECT("[volume]\nfile = a\nfile = a\n", VL_ERR_FORMAT,
           "t.scene:3: [volume] file: duplicate key (first set on line 2)");
    /* A NUL byte inside the buffer. */
    {
        static const char text[] = "[render]\nwidth = 1\0 0\n";
        vl_scene s;
        vl_err err;
        int rc = vl_scene_parse(text, sizeof text - 1, "nul.scene", &s, &err);
        CHECK(rc < 0 && strstr(err.msg, "nul.scene:2: NUL byte in line"));
    }
    /* An over-long line. */
    {
        static char text[5000];
        memset(text, ' ', sizeof text - 1);
        memcpy(text, "[render]\n", 9);
        vl_scene s;
        vl_err err;
        CHECK(parse_str(text, &s, &err) == VL_ERR_RANGE);
        CHECK(strstr(err.msg, "t.scene:2: line longer than 4095 bytes") != NULL);
    }
}

static void test_numbers(void)
{
    EXPECT("[render]\nstep = 0.5x\n", VL_ERR_FORMAT,
           "t.scene:2: [render] step: '0.5x' is not a number");
    EXPECT("[render]\nstep = 0x10\n", VL_ERR_FORMAT,
           "t.scene:2: [render] step: '0x10' is not a number");
    EXPECT("[render]\nstep = .\n", VL_ERR_FORMAT, "t.scene:2: [render] step: '.' is not a number");
    EXPECT("[render]\nstep = 1e\n", VL_ERR_FORMAT,
           "t.scene:2: [render] step: '1e' is not a number");
    EXPECT("[render]\nstep = 0.5 0.6\n", VL_ERR_FORMAT,
           "t.scene:2: [render] step: expected 1 value, got 2");
    EXPECT("[camera]\nazimuth = nan\n", VL_ERR_FORMAT,
           "t.scene:2: [camera] azimuth: 'nan' is not a finite number");
    EXPECT("[camera]\nazimuth = -inf\n", VL_ERR_FORMAT,
           "t.scene:2: [camera] azimuth: '-inf' is not a finite number");
    EXPECT("[camera]\nelevation = Infinity\n", VL_ERR_FORMAT,
           "t.scene:2: [camera] elevation: 'Infinity' is not a finite number");
    EXPECT("[camera]\nelevation = 1e999\n", VL_ERR_RANGE,
           "t.scene:2: [camera] elevation: '1e999' is not a finite number");
    EXPECT("[render]\nwidth = 12.0\n", VL_ERR_FORMAT,
           "t.scene:2: [render] width: '12.0' is not an integer");
    EXPECT("[render]\nwidth = 12px\n", VL_ERR_FORMAT,
           "t.scene:2: [render] width: '12px' is not an integer");
    EXPECT("[render]\nwidth = +12\n", VL_ERR_FORMAT,
           "t.scene:2: [render] width: '+12' is not an integer");
    EXPECT("[volume]\nbyte_skip = 18446744073709551616\n", VL_ERR_RANGE,
           "t.scene:2: [volume] byte_skip: '18446744073709551616' is not a non-negative 64-bit "
           "integer");
    EXPECT("[volume]\nbyte_skip = -1\n", VL_ERR_RANGE,
           "t.scene:2: [volume] byte_skip: '-1' is not a non-negative 64-bit integer");
}

static void test_ranges(void)
{
    EXPECT("[render]\n\nstep = 0\n", VL_ERR_RANGE,
           "t.scene:3: [render] step: '0' is not in 1/1024..1024 voxels");
    EXPECT("[render]\nstep = 1025\n", VL_ERR_RANGE,
           "[render] step: '1025' is not in 1/1024..1024 voxels");
    EXPECT("[render]\nstep = 0.0009765\n", VL_ERR_RANGE,
           "step: '0.0009765' is not in 1/1024..1024");
    EXPECT("[render]\nwidth = 0\n", VL_ERR_RANGE,
           "t.scene:2: [render] width: '0' is not in 1..16384 pixels");
    EXPECT("[render]\nheight = 16385\n", VL_ERR_RANGE,
           "t.scene:2: [render] height: '16385' is not in 1..16384");
    EXPECT("[render]\nwidth = 99999999999999999999999\n", VL_ERR_RANGE,
           "t.scene:2: [render] width: '9999");
    EXPECT("[render]\ntile = 4097\n", VL_ERR_RANGE,
           "t.scene:2: [render] tile: '4097' is not in 1..4096");
    EXPECT("[render]\ntile = 0\n", VL_ERR_RANGE, "t.scene:2: [render] tile: '0' is not in 1..4096");
    EXPECT("[render]\nthreads = 257\n", VL_ERR_RANGE,
           "t.scene:2: [render] threads: '257' is not in 0..256");
    EXPECT("[render]\ntermination = 1\n", VL_ERR_RANGE,
           "t.scene:2: [render] termination: '1' is not in 0..1, 1 excluded");
    EXPECT("[render]\ntermination = -0.1\n", VL_ERR_RANGE,
           "t.scene:2: [render] termination: '-0.1' is not");
    EXPECT("[render]\nbackground = 0 1.5 0\n", VL_ERR_RANGE,
           "t.scene:2: [render] background: '1.5' is not in 0..1");
    EXPECT("[render]\nbackground = 0 1\n", VL_ERR_FORMAT,
           "t.scene:2: [render] background: expected 3 values, got 2");
    EXPECT("[render]\nformat = rgba\n", VL_ERR_FORMAT,
           "t.scene:2: [render] format: 'rgba' is not one of grey8, rgb888, rgb565, xrgb8888");
    EXPECT("[render]\ndither = maybe\n", VL_ERR_FORMAT,
           "t.scene:2: [render] dither: 'maybe' is not one of");
    EXPECT("[render]\ninterpolation = cubic\n", VL_ERR_FORMAT,
           "t.scene:2: [render] interpolation: 'cubic'");
    EXPECT("[render]\norder = random\n", VL_ERR_FORMAT,
           "t.scene:2: [render] order: 'random' is not one of");
    EXPECT("[camera]\nprojection = fisheye\n", VL_ERR_FORMAT,
           "t.scene:2: [camera] projection: 'fisheye'");
    EXPECT("[camera]\nfov = 0\n", VL_ERR_RANGE,
           "t.scene:2: [camera] fov: '0' is not in 0.001..180 degrees");
    EXPECT("[camera]\nfov = 180\n", VL_ERR_RANGE,
           "t.scene:2: [camera] fov: '180' is not in 0.001..180 degrees");
    EXPECT("[camera]\ndistance = -1\n", VL_ERR_RANGE,
           "t.scene:2: [camera] distance: '-1' is not >= 0");
    EXPECT("[camera]\ndistance = fits\n", VL_ERR_FORMAT,
           "t.scene:2: [camera] distance: 'fits' is not a number");
    EXPECT("[camera]\npixel_size = 0\n", VL_ERR_RANGE,
           "t.scene:2: [camera] pixel_size: '0' is not in 1e-6..1e6 voxels per pixel");
    EXPECT("[volume]\ndims = 10 0 10\n", VL_ERR_RANGE,
           "t.scene:2: [volume] dims: '0' is not in 1..16384");
    EXPECT("[volume]\ndims = 10 10\n", VL_ERR_FORMAT,
           "t.scene:2: [volume] dims: expected 3 values, got 2");
    EXPECT("[volume]\ndims = 10 10 10 10\n", VL_ERR_FORMAT,
           "t.scene:2: [volume] dims: expected 3 values, got 4");
    EXPECT("[volume]\ndims = 10 -3 10\n", VL_ERR_RANGE,
           "t.scene:2: [volume] dims: '-3' is not in 1..16384");
    EXPECT("[volume]\nspacing = 1 1 0\n", VL_ERR_RANGE,
           "t.scene:2: [volume] spacing: '0' is not in 1e-9..1e9 physical units");
    EXPECT("[volume]\nspacing = 1 nan 1\n", VL_ERR_FORMAT,
           "t.scene:2: [volume] spacing: 'nan' is not a finite number");
    EXPECT("[volume]\ntype = uint12\n", VL_ERR_FORMAT,
           "t.scene:2: [volume] type: 'uint12' is not a sample type");
    EXPECT("[volume]\nendian = middle\n", VL_ERR_FORMAT,
           "t.scene:2: [volume] endian: 'middle' is not one of little, big");
    EXPECT("[transfer]\nunit = 0\n", VL_ERR_RANGE,
           "t.scene:2: [transfer] unit: '0' is not in 1/1024..1e6 voxels");
}

static void test_points(void)
{
    EXPECT("[transfer]\npoint = 0 0 0 0\n", VL_ERR_FORMAT,
           "t.scene:2: [transfer] point: expected 5 values (VALUE R G B OPACITY), got 4");
    EXPECT("[transfer]\npoint = 0 0 0 0 0 0\n", VL_ERR_FORMAT,
           "t.scene:2: [transfer] point: expected 5 values");
    EXPECT("[transfer]\npoint = 0 0 1.01 0 0\n", VL_ERR_RANGE,
           "t.scene:2: [transfer] point: G '1.01' is not in 0..1");
    EXPECT("[transfer]\npoint = 0 0 0 0 -0.5\n", VL_ERR_RANGE,
           "t.scene:2: [transfer] point: opacity '-0.5' is not in 0..1");
    EXPECT("[transfer]\npoint = nan 0 0 0 0\n", VL_ERR_FORMAT,
           "t.scene:2: [transfer] point: value 'nan' is not a finite number");
    EXPECT("[transfer]\npoint = 1 0.5x 0 0 0\n", VL_ERR_FORMAT,
           "t.scene:2: [transfer] point: R '0.5x' is not a number");
    EXPECT("[transfer]\npoint = 10 0 0 0 0\npoint = 10 1 1 1 1\n# c\npoint = 9.5 0 0 0 0\n",
           VL_ERR_FORMAT,
           "t.scene:5: [transfer] point: value 9.5 is below the previous point's 10 "
           "(values must not decrease)");
    /* One point too many. */
    static char text[(VL_TF_MAX_POINTS + 1) * 32 + 64];
    size_t n = (size_t)snprintf(text, sizeof text, "[transfer]\n");
    for (int i = 0; i <= VL_TF_MAX_POINTS; i++)
        n += (size_t)snprintf(text + n, sizeof text - n, "point = %d 0 0 0 0.5\n", i);
    char expect[64];
    snprintf(expect, sizeof expect, "t.scene:%d: [transfer] point: more than %d points",
             VL_TF_MAX_POINTS + 2, VL_TF_MAX_POINTS);
    EXPECT(text, VL_ERR_RANGE, expect);
}

static void test_name_and_args(void)
{
    vl_scene s;
    vl_err err;
    const char *text = "[render]\nstep = 0\n";
    CHECK(vl_scene_parse(text, strlen(text), "head.scene", &s, &err) == VL_ERR_RANGE);
    CHECK(strcmp(err.msg, "head.scene:2: [render] step: '0' is not in 1/1024..1024 voxels") == 0);
    CHECK(vl_scene_parse(NULL, 5, "x", &s, &err) == VL_ERR_ARG);
    CHECK(vl_scene_parse(text, strlen(text), "x", NULL, &err) == VL_ERR_ARG);
    CHECK(vl_scene_parse(NULL, 0, "x", &s, &err) == 0);
    /* A NULL error sink is allowed. */
    CHECK(vl_scene_parse(text, strlen(text), "x", &s, NULL) == VL_ERR_RANGE);
    /* The length bounds the text: the bad line past len is never seen. */
    CHECK(vl_scene_parse(text, 9, "x", &s, &err) == 0);
}

int main(void)
{
    test_structure();
    test_numbers();
    test_ranges();
    test_points();
    test_name_and_args();
    return check_done("scene_errors");
}
