/* The [effects] section: every key, its range and the limit in the message, --set, the
 * written form read back, and the render settings the effects refuse. */
#include "scene_check.h"

static void test_every_key(void)
{
    const char *text = "[effects]\n"
                       "shading = on\nambient = 0.1\ndiffuse = 0.8\nspecular = 0.5\n"
                       "shininess = 64\ngradient_opacity = yes\n"
                       "scattering = on\nalbedo = 0.25\nanisotropy = -0.5\n"
                       "light_direction = 1 -2 -3\nlight_color = 2 1.5 0\n"
                       "gradient_bits = 6\nlight_grid = 4\n";
    vl_scene s;
    vl_err err;
    CHECK(parse_str(text, &s, &err) == 0);
    CHECK(s.effects.shading == 1 && s.effects.gradient_opacity == 1 && s.effects.scattering == 1);
    CHECK_EQ_DBL(s.effects.ambient, 0.1);
    CHECK_EQ_DBL(s.effects.diffuse, 0.8);
    CHECK_EQ_DBL(s.effects.specular, 0.5);
    CHECK_EQ_DBL(s.effects.shininess, 64);
    CHECK_EQ_DBL(s.effects.albedo, 0.25);
    CHECK_EQ_DBL(s.effects.anisotropy, -0.5);
    CHECK_EQ_DBL(s.effects.light_direction[0], 1);
    CHECK_EQ_DBL(s.effects.light_direction[1], -2);
    CHECK_EQ_DBL(s.effects.light_direction[2], -3);
    CHECK_EQ_DBL(s.effects.light_color[0], 2);
    CHECK_EQ_DBL(s.effects.light_color[1], 1.5);
    CHECK_EQ_DBL(s.effects.light_color[2], 0);
    CHECK(s.effects.gradient_bits == 6 && s.effects.light_grid == 4);
    CHECK(vl_scene_check_values(&s, "t", &err) == 0);
}

/* An empty section, or none, is the defaults: emission-absorption only. */
static void test_defaults(void)
{
    vl_scene s, d;
    vl_err err;
    vl_scene_defaults(&d);
    CHECK(d.effects.shading == 0 && d.effects.scattering == 0 && d.effects.gradient_opacity == 0);
    CHECK(parse_str("[effects]\n", &s, &err) == 0 && memcmp(&s, &d, sizeof s) == 0);
    CHECK(parse_str("[effects]\nshading = off\nscattering = off\n", &s, &err) == 0 &&
          memcmp(&s, &d, sizeof s) == 0);
    CHECK(vl_scene_check_effects(&d, "t", &err) == 0);
    /* The boundaries inside the ranges. */
    CHECK(parse_str("[effects]\nambient = 0\ndiffuse = 1\nshininess = 1\nalbedo = 1\n"
                    "anisotropy = 0.999999\nlight_color = 16 0 16\nlight_direction = 0 0 1e-6\n"
                    "gradient_bits = 2\nlight_grid = 1\n",
                    &s, &err) == 0);
    CHECK(parse_str("[effects]\nshininess = 256\nanisotropy = -0.999999\ngradient_bits = 8\n"
                    "light_grid = 2\nlight_direction = -1e6 1e6 0\n",
                    &s, &err) == 0);
    CHECK(vl_scene_check_values(&s, "t", &err) == 0);
}

static void expect_error(const char *text, const char *expect, int line)
{
    vl_scene s, before;
    vl_err err;
    memset(&s, 0x5a, sizeof s);
    memcpy(&before, &s, sizeof s);
    int rc = parse_str(text, &s, &err);
    if (rc >= 0 || !strstr(err.msg, expect) || memcmp(&s, &before, sizeof s) != 0) {
        fprintf(stderr, "test_scene_effects.c:%d: rc %d, message '%s', want '%s'\n", line, rc,
                err.msg, expect);
        check_failures++;
    }
}
#define EXPECT(text, msg) expect_error(text, msg, __LINE__)

static void test_errors(void)
{
    EXPECT("[effects]\nshading = maybe\n",
           "t.scene:2: [effects] shading: 'maybe' is not one of 0, 1, off, on");
    EXPECT("[effects]\nambient = 1.5\n", "t.scene:2: [effects] ambient: '1.5' is not in 0..1");
    EXPECT("[effects]\ndiffuse = -0.1\n", "[effects] diffuse: '-0.1' is not in 0..1");
    EXPECT("[effects]\nspecular = nan\n", "[effects] specular: 'nan' is not a finite number");
    EXPECT("[effects]\nshininess = 0.5\n", "[effects] shininess: '0.5' is not in 1..256");
    EXPECT("[effects]\nshininess = 300\n", "[effects] shininess: '300' is not in 1..256");
    EXPECT("[effects]\nalbedo = 1.01\n", "[effects] albedo: '1.01' is not in 0..1");
    EXPECT("[effects]\nanisotropy = 1\n",
           "[effects] anisotropy: '1' is not in -1..1, both excluded");
    EXPECT("[effects]\nanisotropy = -1\n",
           "[effects] anisotropy: '-1' is not in -1..1, both excluded");
    EXPECT("[effects]\nlight_direction = 0 0 0\n",
           "[effects] light_direction: 0 0 0 is shorter than 1e-6");
    EXPECT("[effects]\nlight_direction = 0 1e-7 0\n", "is shorter than 1e-6");
    EXPECT("[effects]\nlight_direction = 0 0\n",
           "[effects] light_direction: expected 3 values, got 2");
    EXPECT("[effects]\nlight_direction = 0 0 2e6\n", "'2e6' is not in -1e6..1e6");
    EXPECT("[effects]\nlight_color = 1 -1 1\n", "[effects] light_color: '-1' is not in 0..16");
    EXPECT("[effects]\nlight_color = 1 1 17\n", "[effects] light_color: '17' is not in 0..16");
    EXPECT("[effects]\nlight_color = 1 1 inf\n", "'inf' is not a finite number");
    EXPECT("[effects]\ngradient_bits = 1\n", "[effects] gradient_bits: '1' is not in 2..8 bits");
    EXPECT("[effects]\ngradient_bits = 9\n", "'9' is not in 2..8 bits");
    EXPECT("[effects]\nlight_grid = 3\n",
           "[effects] light_grid: '3' is not 1, 2 or 4 voxels per cell");
    EXPECT("[effects]\nlight_grid = 8\n", "'8' is not 1, 2 or 4 voxels per cell");
    EXPECT("[effects]\nlight_grid = 0\n", "'0' is not 1, 2 or 4 voxels per cell");
    EXPECT("[effects]\nshading = on\nshading = off\n", "duplicate key (first set on line 2)");
    EXPECT("[effects]\nlight = 1\n", "t.scene:2: [effects] unknown key 'light'");
    EXPECT("[render]\nshading = on\n", "[render] unknown key 'shading'");
}

static void test_override(void)
{
    vl_scene s, f;
    vl_err err;
    vl_scene_defaults(&s);
    CHECK(vl_scene_override(&s, "effects.shading=on", &err) == 0 && s.effects.shading == 1);
    CHECK(vl_scene_override(&s, "effects.light_direction=1 0 -1", &err) == 0);
    CHECK(vl_scene_override(&s, "effects.light_grid=1", &err) == 0 && s.effects.light_grid == 1);
    CHECK(vl_scene_override(&s, "effects.anisotropy=0.3", &err) == 0);
    /* The same scene as the file that says the same. */
    CHECK(parse_str("[effects]\nshading = on\nlight_direction = 1 0 -1\nlight_grid = 1\n"
                    "anisotropy = 0.3\n",
                    &f, &err) == 0);
    CHECK(memcmp(&s, &f, sizeof s) == 0);
    /* A refused override names the key and the limit and leaves the scene as it was. */
    CHECK(vl_scene_override(&s, "effects.anisotropy=1", &err) < 0 &&
          strstr(err.msg, "--set: [effects] anisotropy: '1' is not in -1..1, both excluded"));
    CHECK(vl_scene_override(&s, "effects.light_direction=0 0 0", &err) < 0 &&
          strstr(err.msg, "--set: [effects] light_direction:"));
    CHECK(memcmp(&s, &f, sizeof s) == 0);
}

static void test_round_trip(void)
{
    static char text[1 << 16];
    vl_scene a, b;
    vl_err err;
    vl_scene_defaults(&a);
    a.effects.shading = 1;
    a.effects.ambient = 0.1 / 3;
    a.effects.shininess = 1.0 + 1.0 / 3;
    a.effects.scattering = 1;
    a.effects.gradient_opacity = 1;
    a.effects.anisotropy = -0.7;
    a.effects.light_direction[0] = 0.1;
    a.effects.light_direction[1] = -1e-3;
    a.effects.light_color[2] = 15.5;
    a.effects.gradient_bits = 5;
    a.effects.light_grid = 4;
    int n = vl_scene_format(&a, text, sizeof text);
    CHECK(n > 0 && strstr(text, "\n[effects]\nshading = on\n"));
    CHECK(n > 0 && strstr(text, "\ngradient_bits = 5\nlight_grid = 4\n"));
    CHECK(n > 0 && vl_scene_parse(text, (size_t)n, "rt", &b, &err) == 0);
    CHECK(memcmp(&a, &b, sizeof a) == 0);
}

/* Scenes filled in code are held to the parser's ranges, and the effects to the render
 * settings both renderers define them for. */
static void test_checks(void)
{
    vl_scene s;
    vl_err err;
    vl_scene_defaults(&s);
    s.effects.anisotropy = 1;
    CHECK(vl_scene_check_values(&s, "t", &err) < 0 && strstr(err.msg, "[effects] anisotropy 1"));
    vl_scene_defaults(&s);
    s.effects.light_direction[2] = 0;
    CHECK(vl_scene_check_values(&s, "t", &err) < 0 && strstr(err.msg, "light_direction"));
    vl_scene_defaults(&s);
    s.effects.light_grid = 3;
    CHECK(vl_scene_check_values(&s, "t", &err) < 0 && strstr(err.msg, "[effects] light_grid 3"));
    vl_scene_defaults(&s);
    s.effects.light_color[1] = 0.0 / 0.0;
    CHECK(vl_scene_check_values(&s, "t", &err) < 0 && strstr(err.msg, "light_color"));

    static const struct {
        const char *set, *need;
    } refused[] = {
        {"render.algorithm=shells", "need render.algorithm = raycast"},
        {"render.order=back-to-front", "need render.order = front-to-back"},
        {"render.interpolation=nearest", "need render.interpolation = trilinear"},
        {"render.preintegrated=on", "need render.preintegrated = off"},
        {"render.precision=balanced", "need render.precision = high"},
    };
    static const char *const effects[] = {"effects.shading=on", "effects.scattering=on",
                                          "effects.shading=on"};
    for (size_t i = 0; i < sizeof refused / sizeof refused[0]; i++) {
        vl_scene_defaults(&s);
        CHECK(vl_scene_override(&s, refused[i].set, &err) == 0);
        CHECK(vl_scene_check_effects(&s, "t", &err) == 0); /* no effect: nothing refused */
        for (size_t k = 0; k < 3; k++) {
            vl_scene e = s;
            CHECK(vl_scene_override(&e, effects[k], &err) == 0);
            if (k == 2) /* gradient opacity comes with shading */
                CHECK(vl_scene_override(&e, "effects.gradient_opacity=on", &err) == 0);
            CHECK(vl_scene_check_effects(&e, "t", &err) == VL_ERR_UNSUPPORTED &&
                  strstr(err.msg, refused[i].need));
        }
    }
}

static void test_combinations(void)
{
    vl_scene s;
    vl_err err;
    vl_scene_defaults(&s);
    s.effects.gradient_opacity = 1;
    CHECK(vl_scene_check_effects(&s, "t", &err) == VL_ERR_UNSUPPORTED &&
          strstr(err.msg, "gradient_opacity needs shading = on"));
    s.effects.shading = 1;
    CHECK(vl_scene_check_effects(&s, "t", &err) == 0);
    vl_scene_defaults(&s);
    s.effects.scattering = 1;
    s.camera.projection = VL_PERSPECTIVE;
    CHECK(vl_scene_check_effects(&s, "t", &err) == VL_ERR_UNSUPPORTED &&
          strstr(err.msg, "scattering needs camera.projection = orthographic"));
    s.effects.scattering = 0;
    s.effects.shading = 1; /* shading works in perspective */
    CHECK(vl_scene_check_effects(&s, "t", &err) == 0);
}

int main(void)
{
    test_every_key();
    test_defaults();
    test_errors();
    test_override();
    test_round_trip();
    test_checks();
    test_combinations();
    return check_done("scene_effects");
}
