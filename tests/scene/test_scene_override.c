/* --set overrides: the file's validation, "--set" in messages, points appended or replaced. */
#include "scene_check.h"

static void expect_fail(vl_scene *s, const char *set, int code, const char *msg, int line)
{
    vl_scene before;
    vl_err err;
    memcpy(&before, s, sizeof before);
    int rc = vl_scene_override(s, set, &err);
    if (rc >= 0 || (code && rc != code) || !strstr(err.msg, msg) ||
        memcmp(&before, s, sizeof before) != 0) {
        fprintf(stderr, "test_scene_override.c:%d: '%s': rc %d, message '%s', want '%s'%s\n", line,
                set, rc, err.msg, msg,
                memcmp(&before, s, sizeof before) ? ", and the scene changed" : "");
        check_failures++;
    }
}
#define EXPECT_FAIL(s, set, code, msg) expect_fail(s, set, code, msg, __LINE__)

static int ov(vl_scene *s, const char *set)
{
    vl_err err;
    int rc = vl_scene_override(s, set, &err);
    if (rc)
        fprintf(stderr, "  '%s': %s\n", set, err.msg);
    return rc;
}

static void test_values(void)
{
    vl_scene s;
    vl_scene_defaults(&s);
    CHECK(ov(&s, "render.step=0.25") == 0);
    CHECK_EQ_DBL(s.render.step_vox, 0.25);
    CHECK(ov(&s, "  render . width =  640 ") == 0);
    CHECK(s.render.width == 640);
    CHECK(ov(&s, "render.background=0 0.5 1") == 0);
    CHECK_EQ_DBL(s.render.background[1], 0.5);
    CHECK(ov(&s, "volume.file=other dir/v#1.raw") == 0);
    CHECK(strcmp(s.volume.file, "other dir/v#1.raw") == 0);
    CHECK(ov(&s, "volume.file=a.raw") == 0);
    CHECK(strcmp(s.volume.file, "a.raw") == 0);
    /* A shorter path leaves no bytes of the longer one behind. */
    CHECK(s.volume.file[6] == '\0' && s.volume.file[10] == '\0');
    CHECK(ov(&s, "volume.dims=4 5 6") == 0 && s.volume.has_dims && s.volume.dims[2] == 6);
    CHECK(ov(&s, "camera.projection=perspective") == 0 && s.camera.projection == VL_PERSPECTIVE);
    CHECK(ov(&s, "camera.distance=300") == 0 && !s.camera.distance_fit);
    CHECK_EQ_DBL(s.camera.distance, 300);
    CHECK(ov(&s, "camera.distance=fit") == 0 && s.camera.distance_fit && s.camera.distance == 0);
    CHECK(ov(&s, "render.dither=on") == 0 && s.render.dither == 1);
    /* Later overrides win: no duplicate check across --set. */
    CHECK(ov(&s, "render.step=0.5") == 0 && ov(&s, "render.step=2") == 0);
    CHECK_EQ_DBL(s.render.step_vox, 2);
}

static void test_errors(void)
{
    vl_scene s;
    vl_scene_defaults(&s);
    EXPECT_FAIL(&s, "render.step=0", VL_ERR_RANGE,
                "--set: [render] step: '0' is not in 1/1024..1024 voxels");
    EXPECT_FAIL(&s, "render.step=0.5x", VL_ERR_FORMAT,
                "--set: [render] step: '0.5x' is not a number");
    EXPECT_FAIL(&s, "render.step=nan", VL_ERR_FORMAT,
                "--set: [render] step: 'nan' is not a finite number");
    EXPECT_FAIL(&s, "render.step=", VL_ERR_FORMAT, "--set: [render] step: missing value");
    EXPECT_FAIL(&s, "render.stepp=1", VL_ERR_FORMAT, "--set: [render] unknown key 'stepp'");
    EXPECT_FAIL(&s, "lights.step=1", VL_ERR_FORMAT, "--set: unknown section [lights]");
    EXPECT_FAIL(&s, "step=1", VL_ERR_FORMAT, "--set: expected 'section.key=value', got 'step=1'");
    EXPECT_FAIL(&s, "render.step", VL_ERR_FORMAT, "--set: expected 'section.key=value'");
    EXPECT_FAIL(&s, "render.background=0 0", VL_ERR_FORMAT,
                "--set: [render] background: expected 3 values, got 2");
    EXPECT_FAIL(&s, "volume.dims=1 2 3 4", VL_ERR_FORMAT,
                "--set: [volume] dims: expected 3 values");
    EXPECT_FAIL(&s, "camera.fov=180", VL_ERR_RANGE,
                "--set: [camera] fov: '180' is not in 0.001..180");
    /* No line number: the message names --set only. */
    vl_err err;
    CHECK(vl_scene_override(&s, "render.tile=0", &err) == VL_ERR_RANGE);
    CHECK(strncmp(err.msg, "--set: [render] tile: ", 22) == 0);
    CHECK(vl_scene_override(NULL, "render.tile=1", &err) == VL_ERR_ARG);
    CHECK(vl_scene_override(&s, NULL, &err) == VL_ERR_ARG);
}

static void test_points(void)
{
    vl_scene s;
    vl_err err;
    CHECK(parse_str("[transfer]\npoint = 0 0 0 0 0\npoint = 10 1 1 1 1\n", &s, &err) == 0);
    /* point appends, after the same order check as the file. */
    CHECK(ov(&s, "transfer.point=20 1 0 0 0.5") == 0);
    CHECK(s.transfer.n_points == 3);
    CHECK_EQ_DBL(s.transfer.points[2].value, 20);
    CHECK_EQ_DBL(s.transfer.points[2].opacity, 0.5);
    EXPECT_FAIL(&s, "transfer.point=15 0 0 0 0", VL_ERR_FORMAT,
                "--set: [transfer] point: value 15 is below the previous point's 20");
    EXPECT_FAIL(&s, "transfer.point=25 0 0 2 0", VL_ERR_RANGE,
                "--set: [transfer] point: B '2' is not in 0..1");

    /* points replaces the whole list. */
    CHECK(ov(&s, "transfer.points=5 0 0 0 0; 6 0.5 0.5 0.5 0.25 ;7 1 1 1 1") == 0);
    CHECK(s.transfer.n_points == 3);
    CHECK_EQ_DBL(s.transfer.points[0].value, 5);
    CHECK_EQ_DBL(s.transfer.points[1].opacity, 0.25);
    CHECK_EQ_DBL(s.transfer.points[2].value, 7);
    CHECK(ov(&s, "transfer.points=1 0 0 0 0") == 0);
    CHECK(s.transfer.n_points == 1);
    /* The replaced points leave no trace behind the new count. */
    CHECK(s.transfer.points[1].value == 0 && s.transfer.points[2].opacity == 0);
    CHECK_EQ_DBL(s.transfer.unit_vox, 1);
    EXPECT_FAIL(&s, "transfer.points=5 0 0 0 0; 4 0 0 0 0", VL_ERR_FORMAT,
                "--set: [transfer] points: point 2: value 4 is below the previous point's 5");
    EXPECT_FAIL(&s, "transfer.points=5 0 0 0 0; 6 0 0 0", VL_ERR_FORMAT,
                "--set: [transfer] points: point 2: expected 5 values");
    EXPECT_FAIL(
        &s, "transfer.points=5 0 0 0 0;", VL_ERR_FORMAT,
        "--set: [transfer] points: point 2: expected 5 values (VALUE R G B OPACITY), got 0");
    EXPECT_FAIL(&s, "transfer.points=5 0 0 0 x", VL_ERR_FORMAT,
                "--set: [transfer] points: point 1: opacity 'x' is not a number");
    /* An empty list clears the points. */
    CHECK(ov(&s, "transfer.points=") == 0 && s.transfer.n_points == 0);

    /* Too many, by appending and by list. */
    char set[64];
    for (int i = 0; i < VL_TF_MAX_POINTS; i++) {
        snprintf(set, sizeof set, "transfer.point=%d 0 0 0 0", i);
        CHECK(ov(&s, set) == 0);
    }
    EXPECT_FAIL(&s, "transfer.point=1000 0 0 0 0", VL_ERR_RANGE,
                "--set: [transfer] point: more than 256 points");
    static char list[(VL_TF_MAX_POINTS + 1) * 16 + 32];
    size_t n = (size_t)snprintf(list, sizeof list, "transfer.points=");
    for (int i = 0; i <= VL_TF_MAX_POINTS; i++)
        n += (size_t)snprintf(list + n, sizeof list - n, "%s%d 0 0 0 0", i ? ";" : "", i);
    CHECK(n < sizeof list);
    EXPECT_FAIL(&s, list, VL_ERR_RANGE,
                "--set: [transfer] points: point 257: more than 256 points");
}

/* An override and the same key in a file end in the same struct. */
static void test_same_as_file(void)
{
    static const char *const keys[][2] = {
        {"render.step", "0.125"},    {"render.format", "grey8"},
        {"camera.azimuth", "-45.5"}, {"camera.pixel_size", "0.5"},
        {"volume.type", "int16"},    {"volume.byte_skip", "12"},
        {"transfer.unit", "4"},      {"transfer.point", "3 0.5 0.5 0.5 0.5"},
        {"render.termination", "0"}, {"volume.spacing", "1 2 3"},
    };
    for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++) {
        char text[128], set[128], section[16];
        const char *dot = strchr(keys[i][0], '.');
        snprintf(section, sizeof section, "%.*s", (int)(dot - keys[i][0]), keys[i][0]);
        snprintf(text, sizeof text, "[%s]\n%s = %s\n", section, dot + 1, keys[i][1]);
        snprintf(set, sizeof set, "%s=%s", keys[i][0], keys[i][1]);
        vl_scene a, b;
        vl_err err;
        CHECK(parse_str(text, &a, &err) == 0);
        vl_scene_defaults(&b);
        CHECK(ov(&b, set) == 0);
        CHECK(memcmp(&a, &b, sizeof a) == 0);
    }
}

int main(void)
{
    test_values();
    test_errors();
    test_points();
    test_same_as_file();
    return check_done("scene_override");
}
