/* Knob mapping: configuration parsing, steps, limits, wrap, acceleration, presets, and
 * that the transfer function is rebuilt only when a parameter changed. */
#include <math.h>
#include "knob_check.h"
#include "vl_error.h"

static vl_knob_config cfg;
static vl_knob_map map;
static vl_scene scene;

static vl_knob_event turn(uint16_t knob, int32_t delta, uint64_t t_ms)
{
    vl_knob_event e = {t_ms * 1000, delta, knob, 0, VL_KNOB_TURN};
    return e;
}

static vl_knob_event press(uint16_t knob, uint8_t button)
{
    vl_knob_event e = {0, 0, knob, button, VL_KNOB_PRESS};
    return e;
}

static void base_scene(void)
{
    vl_scene_defaults(&scene);
    vl_scene_transfer *tf = &scene.transfer;
    tf->unit_vox = 1;
    tf->n_points = 3;
    tf->points[0] = (vl_tf_point){0, 0, 0, 0, 0};
    tf->points[1] = (vl_tf_point){100, 1, 0.5, 0, 0.5};
    tf->points[2] = (vl_tf_point){200, 1, 1, 1, 1};
}

static int parse(const char *text, char *err, size_t n)
{
    vl_knob_config_defaults(&cfg);
    return vl_knob_config_parse(&cfg, text, strlen(text), "board.conf", err, n);
}

static void test_parse(void)
{
    char err[256];
    const char *text = "# a board file: only [knobs] is ours\n"
                       "[display]\n"
                       "knob.9 = nonsense that is not ours\n"
                       "[knobs]\n"
                       "hid.0 = any\n"
                       "hid.1 = 256c:0060   # Huion Dial 2\n"
                       "hid.1.knob = 4\n"
                       "hid.2 = usage:1:37\n"
                       "hid.rescan_ms = 250\n"
                       "encoder.0.chip = gpio-sim.0-node0\n"
                       "encoder.0.a = 3\n"
                       "encoder.0.b = 4\n"
                       "encoder.0.button = 5\n"
                       "encoder.0.mode = half\n"
                       "encoder.0.debounce_ms = 2.5\n"
                       "encoder.0.knob = 7\n"
                       "  knob.0 = window_centre\n"
                       "knob.0.step = 10\n"
                       "knob.0.accel = 3\n"
                       "knob.7=azimuth_deg\n"
                       "button.0 = preset_next\n"
                       "button.0.2 = reset\n"
                       "opacity_scale.max = 2\n"
                       "preset.1 = 0 1 0 0 0, 50 1 0 0 1\n"
                       "preset.2 = 10 0 0 1 0.5\n"
                       "[other]\n"
                       "knob.0 = threshold\n";
    CHECK_EQ(parse(text, err, sizeof err), VL_OK);
    if (err[0])
        fprintf(stderr, "%s\n", err);
    CHECK_EQ(cfg.n_hid, 3);
    CHECK_EQ(cfg.hid[0].kind, VL_HID_MATCH_ANY);
    CHECK_EQ(cfg.hid[1].kind, VL_HID_MATCH_ID);
    CHECK_EQ(cfg.hid[1].vid, 0x256c);
    CHECK_EQ(cfg.hid[1].pid, 0x0060);
    CHECK_EQ(cfg.hid[1].knob_base, 4);
    CHECK_EQ(cfg.hid[2].usage, VL_HID_GD_DIAL);
    CHECK_EQ(cfg.hid_rescan_ms, 250);
    CHECK_EQ(cfg.n_encoders, 1);
    CHECK(!strcmp(cfg.encoders[0].chip, "gpio-sim.0-node0"));
    CHECK_EQ(cfg.encoders[0].line_a, 3);
    CHECK_EQ(cfg.encoders[0].line_b, 4);
    CHECK_EQ(cfg.encoders[0].line_button, 5);
    CHECK_EQ(cfg.encoders[0].steps, VL_QUAD_HALF_STEP);
    CHECK_EQ(cfg.encoders[0].debounce_us, 2500);
    CHECK_EQ(cfg.encoders[0].knob, 7);
    CHECK_EQ(cfg.n_turns, 2);
    CHECK_EQ(cfg.turns[0].param, VL_PARAM_WINDOW_CENTRE); /* not "threshold" from [other] */
    CHECK_NEAR(cfg.turns[0].step, 10, 0);
    CHECK_NEAR(cfg.turns[0].accel, 3, 0);
    CHECK_EQ(cfg.turns[1].knob, 7);
    CHECK_EQ(cfg.n_buttons, 2);
    CHECK_EQ(cfg.buttons[1].button, 2);
    CHECK_EQ(cfg.buttons[1].action, VL_ACTION_RESET);
    CHECK(cfg.limits[VL_PARAM_OPACITY_SCALE].has_max);
    CHECK_EQ(cfg.n_presets, 3);
    CHECK_EQ(cfg.presets[1].n_points, 2);
    CHECK_NEAR(cfg.presets[1].points[1].opacity, 1, 0);

    /* Encoder defaults when only its lines are given. */
    CHECK_EQ(parse("encoder.1.a = 8\n", err, sizeof err), VL_OK);
    CHECK_EQ(cfg.n_encoders, 2);
    CHECK_EQ(cfg.encoders[1].line_a, 8);
    CHECK_EQ(cfg.encoders[1].line_b, 1);
    CHECK_EQ(cfg.encoders[1].knob, 1);
    CHECK_EQ(cfg.encoders[1].steps, VL_QUAD_FULL_STEP);
    CHECK_EQ(cfg.encoders[1].line_button, -1);
    CHECK_EQ(cfg.encoders[1].button_active_low, VL_BUTTON_AUTO);

    /* Errors name the file and line. */
    static const struct {
        const char *text, *msg;
    } bad[] = {
        {"knob.0 = brightness\n", "board.conf:1: unknown parameter 'brightness'"},
        {"\n\nknob.0.step = x\n", "board.conf:3: step: expected a number >= 0"},
        {"knob.0.step = 2\n", "board.conf: knob.0: settings given but no parameter"},
        {"hid = 12345\n", "board.conf:1: hid: expected any, VID:PID or usage:PAGE:ID, got '12345'"},
        {"preset.2 = 0 0 0 0 0\n",
         "board.conf: preset.1 missing (presets are numbered from 1 without gaps)"},
        {"preset.1 = 5 0 0 0 0, 4 0 0 0 0\n",
         "board.conf:1: preset: point values must not decrease"},
        {"preset.1 = 5 0 0 0\n",
         "board.conf:1: preset: expected 5 numbers per point (value r g b opacity)"},
        {"encoder.0.mode = quarter\n", "board.conf:1: mode: full or half"},
        {"button.0 = explode\n",
         "board.conf:1: unknown action 'explode' (preset_next, preset_prev, reset, none)"},
        {"opacity_scale.min = 3\nopacity_scale.max = 1\n",
         "board.conf: opacity_scale: min must be below max"},
        {"knob.0\n", "board.conf:1: expected 'key = value', got 'knob.0'"},
        {"[knobs\n", "board.conf:1: malformed section header '[knobs'"},
        {"volume = 3\n", "board.conf:1: unknown key 'volume'"},
        {"knob.-1 = threshold\n", "board.conf:1: knob: id 0..65535"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        err[0] = 0;
        int rc = parse(bad[i].text, err, sizeof err);
        if (rc != VL_ERR_FORMAT || strcmp(err, bad[i].msg)) {
            fprintf(stderr, "config '%s': rc %d, message '%s', expected '%s'\n", bad[i].text, rc,
                    err, bad[i].msg);
            check_failures++;
        }
    }
    vl_knob_config_defaults(&cfg);
    CHECK_EQ(vl_knob_config_set(&cfg, "knob.3=elevation_deg", err, sizeof err), VL_OK);
    CHECK_EQ(cfg.turns[0].param, VL_PARAM_ELEVATION_DEG);
}

static void setup(const char *text)
{
    char err[256];
    base_scene();
    if (parse(text, err, sizeof err)) {
        fprintf(stderr, "setup: %s\n", err);
        check_failures++;
    }
    vl_knob_map_init(&map, &cfg, &scene);
    vl_knob_map_take_changes(&map);
}

static void test_steps_limits(void)
{
    setup("knob.0 = window_centre\nknob.0.step = 10\n"
          "knob.1 = opacity_scale\nopacity_scale.step = 0.5\nopacity_scale.max = 2\n"
          "knob.2 = azimuth_deg\nazimuth_deg.step = 90\n"
          "knob.3 = elevation_deg\nknob.3.step = 30\n"
          "knob.4 = window_width\nknob.4.invert = 1\n");
    /* Defaults from the scene: the window is the TF's own span. */
    CHECK_NEAR(map.p.window_centre, 100, 0);
    CHECK_NEAR(map.p.window_width, 200, 0);
    CHECK_NEAR(map.p.opacity_scale, 1, 0);
    vl_knob_event e = turn(0, 3, 1000);
    CHECK_EQ(vl_knob_map_feed(&map, &e), VL_KNOB_CHANGED_TF);
    CHECK_NEAR(map.p.window_centre, 130, 1e-12);
    e = turn(0, -1, 2000);
    vl_knob_map_feed(&map, &e);
    CHECK_NEAR(map.p.window_centre, 120, 1e-12);
    /* Limits: the centre stops one span beyond the TF's ends. */
    e = turn(0, 1000, 3000);
    vl_knob_map_feed(&map, &e);
    CHECK_NEAR(map.p.window_centre, 400, 0);
    CHECK_EQ(vl_knob_map_feed(&map, &e), 0);
    e = turn(1, 10, 0);
    CHECK_EQ(vl_knob_map_feed(&map, &e), VL_KNOB_CHANGED_TF);
    CHECK_NEAR(map.p.opacity_scale, 2, 0);
    CHECK_EQ(vl_knob_map_feed(&map, &e), 0); /* at the limit: nothing to rebuild */
    e = turn(1, -1, 0);
    vl_knob_map_feed(&map, &e);
    CHECK_NEAR(map.p.opacity_scale, 1.5, 1e-12);
    /* Azimuth wraps, elevation stops. */
    e = turn(2, -1, 0);
    CHECK_EQ(vl_knob_map_feed(&map, &e), VL_KNOB_CHANGED_CAMERA);
    CHECK_NEAR(map.p.azimuth_deg, 270, 1e-12);
    e = turn(2, 3, 0);
    vl_knob_map_feed(&map, &e);
    CHECK_NEAR(map.p.azimuth_deg, 180, 1e-12);
    e = turn(3, 5, 0);
    vl_knob_map_feed(&map, &e);
    CHECK_NEAR(map.p.elevation_deg, 90, 0);
    e = turn(4, 1, 0);
    vl_knob_map_feed(&map, &e);
    CHECK_NEAR(map.p.window_width, 198, 1e-12); /* inverted, step = span / 100 */
    /* Unbound knobs, releases and button-turns change nothing. */
    e = turn(9, 1, 0);
    CHECK_EQ(vl_knob_map_feed(&map, &e), 0);
    e = press(0, 0);
    CHECK_EQ(vl_knob_map_feed(&map, &e), 0);
    CHECK_EQ(vl_knob_map_take_changes(&map), VL_KNOB_CHANGED_TF | VL_KNOB_CHANGED_CAMERA);
    CHECK_EQ(vl_knob_map_take_changes(&map), 0);
}

static void test_accel(void)
{
    setup("knob.0 = azimuth_deg\nknob.0.step = 1\nknob.0.accel = 3\nknob.0.accel_ms = 40\n"
          "azimuth_deg.min = -1000\nazimuth_deg.max = 1000\n");
    vl_knob_event e = turn(0, 1, 1000);
    vl_knob_map_feed(&map, &e); /* first detent: no interval yet */
    CHECK_NEAR(map.p.azimuth_deg, 1, 1e-12);
    e = turn(0, 1, 1100); /* 100 ms later: slow, gain 1 */
    vl_knob_map_feed(&map, &e);
    CHECK_NEAR(map.p.azimuth_deg, 2, 1e-12);
    e = turn(0, 1, 1110); /* 10 ms: gain 1 + 3 * (1 - 10/40) */
    vl_knob_map_feed(&map, &e);
    CHECK_NEAR(map.p.azimuth_deg, 2 + 3.25, 1e-12);
    e = turn(0, -2, 1110); /* 0 ms: gain 4 */
    vl_knob_map_feed(&map, &e);
    CHECK_NEAR(map.p.azimuth_deg, 5.25 - 8, 1e-12);
    e = turn(0, 1, 1150); /* exactly 40 ms: gain 1 */
    vl_knob_map_feed(&map, &e);
    CHECK_NEAR(map.p.azimuth_deg, -1.75, 1e-12);
    /* Explicit limits turn wrap off for azimuth. */
    e = turn(0, 5000, 9000);
    vl_knob_map_feed(&map, &e);
    CHECK_NEAR(map.p.azimuth_deg, 1000, 0);
}

static void test_presets_reset(void)
{
    setup("knob.0 = preset\nbutton.0 = preset_next\nbutton.0.1 = preset_prev\n"
          "button.0.2 = reset\nknob.1 = threshold\n"
          "preset.1 = 0 1 0 0 0, 10 1 0 0 1\npreset.2 = 0 0 0 1 0, 10 0 0 1 1\n");
    CHECK_EQ(map.p.preset, 0);
    vl_knob_event e = press(0, 0);
    CHECK_EQ(vl_knob_map_feed(&map, &e), VL_KNOB_CHANGED_TF);
    CHECK_EQ(map.p.preset, 1);
    e = press(0, 1);
    vl_knob_map_feed(&map, &e);
    vl_knob_map_feed(&map, &e);
    CHECK_EQ(map.p.preset, 2); /* 1 -> 0 -> 2: wraps */
    e = turn(0, 2, 0);
    vl_knob_map_feed(&map, &e);
    CHECK_EQ(map.p.preset, 1);
    e = turn(0, -4, 0);
    vl_knob_map_feed(&map, &e);
    CHECK_EQ(map.p.preset, 0);
    e = turn(0, 3, 0);
    CHECK_EQ(vl_knob_map_feed(&map, &e), 0); /* a full round: the same preset */
    vl_scene_transfer tf;
    e = press(0, 0);
    vl_knob_map_feed(&map, &e);
    vl_knob_map_transfer(&map, &tf);
    /* Preset 1 (span 0..10) is spread over the scene's window (0..200). */
    CHECK_EQ(tf.n_points, 2);
    CHECK_NEAR(tf.points[0].value, 0, 1e-12);
    CHECK_NEAR(tf.points[1].value, 200, 1e-12);
    CHECK_NEAR(tf.unit_vox, 1, 0);
    e = turn(1, 10, 0);
    vl_knob_map_feed(&map, &e);
    CHECK_NEAR(map.p.threshold, 20, 1e-12);
    vl_knob_map_take_changes(&map);
    e = press(0, 2);
    CHECK_EQ(vl_knob_map_feed(&map, &e), VL_KNOB_CHANGED_TF);
    CHECK_EQ(map.p.preset, 0);
    CHECK_NEAR(map.p.threshold, 0, 0);
    CHECK_EQ(vl_knob_map_feed(&map, &e), 0); /* reset twice: nothing more */
}

/* The TF the renderer would build, evaluated like the core does (linear, constant beyond). */
static double opacity_at(const vl_scene_transfer *tf, double v)
{
    if (v <= tf->points[0].value) {
        int i = 0; /* the last of the points at the first value */
        while (i + 1 < tf->n_points && tf->points[i + 1].value == tf->points[0].value &&
               v == tf->points[0].value)
            i++;
        return tf->points[i].opacity;
    }
    for (int i = 0; i + 1 < tf->n_points; i++) {
        const vl_tf_point *a = &tf->points[i], *b = &tf->points[i + 1];
        if (v >= a->value && v < b->value)
            return a->opacity + (b->opacity - a->opacity) * (v - a->value) / (b->value - a->value);
    }
    return tf->points[tf->n_points - 1].opacity;
}

static void test_apply_transfer(void)
{
    base_scene();
    vl_scene_transfer out;
    vl_knob_apply_transfer(&scene.transfer, 1, 100, 200, 0, 0, &out);
    CHECK_EQ(out.n_points, 3);
    CHECK(!memcmp(out.points, scene.transfer.points, sizeof out.points[0] * 3)); /* identity */

    vl_knob_apply_transfer(&scene.transfer, 1.5, 150, 100, 0, 0, &out);
    CHECK_EQ(out.n_points, 3);
    CHECK_NEAR(out.points[0].value, 100, 1e-12);
    CHECK_NEAR(out.points[1].value, 150, 1e-12);
    CHECK_NEAR(out.points[2].value, 200, 1e-12);
    CHECK_NEAR(out.points[1].opacity, 0.75, 1e-12);
    CHECK_NEAR(out.points[2].opacity, 1, 0); /* clamped */
    CHECK_NEAR(out.points[1].g, 0.5, 0);     /* colours untouched */

    vl_knob_apply_transfer(&scene.transfer, 1.5, 150, 100, 1, 120, &out);
    CHECK_EQ(out.n_points, 5);
    CHECK_NEAR(out.points[1].value, 120, 0);
    CHECK_NEAR(out.points[1].opacity, 0, 0);
    CHECK_NEAR(out.points[2].value, 120, 0);
    CHECK_NEAR(out.points[2].opacity, 0.3, 1e-12); /* 0.4 of the way from 0 to 0.75 */
    CHECK_NEAR(out.points[2].r, 0.4, 1e-12);
    CHECK_NEAR(opacity_at(&out, 119.999), 0, 0);
    CHECK_NEAR(opacity_at(&out, 120), 0.3, 1e-12);
    CHECK_NEAR(opacity_at(&out, 175), 0.875, 1e-12);
    /* Below the first point: the constant part below the threshold goes. */
    scene.transfer.points[0].opacity = 0.2;
    vl_knob_apply_transfer(&scene.transfer, 1, 100, 200, 1, -50, &out);
    CHECK_EQ(out.n_points, 5);
    CHECK_NEAR(opacity_at(&out, -60), 0, 0);
    CHECK_NEAR(opacity_at(&out, -50), 0.2, 0);
    CHECK_NEAR(opacity_at(&out, -10), 0.2, 0);
    /* Above the last: everything below goes, the constant part above stays. */
    vl_knob_apply_transfer(&scene.transfer, 1, 100, 200, 1, 300, &out);
    CHECK_EQ(out.n_points, 5);
    CHECK_NEAR(opacity_at(&out, 250), 0, 0);
    CHECK_NEAR(opacity_at(&out, 300), 1, 0);
    for (int i = 1; i < out.n_points; i++)
        CHECK(out.points[i].value >= out.points[i - 1].value);
    /* In place. */
    vl_scene_transfer same = scene.transfer;
    vl_knob_apply_transfer(&same, 0.5, 100, 200, 0, 0, &same);
    CHECK_NEAR(same.points[2].opacity, 0.5, 0);
}

/* The loop a kiosk runs: rebuild only when the feed says so. */
static void test_rebuild_only_on_change(void)
{
    setup("knob.0 = opacity_scale\nopacity_scale.max = 1.1\nknob.1 = azimuth_deg\n"
          "button.0 = preset_next\n");
    static const struct {
        vl_knob_event e;
        int tf, cam;
    } seq[] = {
        {{0, 1, 0, 0, VL_KNOB_TURN}, 1, 0},  /* 1 -> 1.05 */
        {{0, 1, 0, 0, VL_KNOB_TURN}, 1, 0},  /* -> 1.1 */
        {{0, 1, 0, 0, VL_KNOB_TURN}, 0, 0},  /* at the limit */
        {{0, 5, 7, 0, VL_KNOB_TURN}, 0, 0},  /* unbound knob */
        {{0, 0, 0, 0, VL_KNOB_PRESS}, 0, 0}, /* one preset only: next is the same */
        {{0, 0, 0, 0, VL_KNOB_RELEASE}, 0, 0}, {{0, 2, 1, 0, VL_KNOB_TURN}, 0, 1}, /* camera only */
        {{0, -1, 0, 0, VL_KNOB_TURN}, 1, 0},
    };
    int tf_builds = 0, camera_moves = 0;
    for (size_t i = 0; i < sizeof seq / sizeof seq[0]; i++) {
        vl_knob_map_feed(&map, &seq[i].e);
        unsigned c = vl_knob_map_take_changes(&map);
        tf_builds += !!(c & VL_KNOB_CHANGED_TF);
        camera_moves += !!(c & VL_KNOB_CHANGED_CAMERA);
        CHECK_EQ(!!(c & VL_KNOB_CHANGED_TF), seq[i].tf);
        CHECK_EQ(!!(c & VL_KNOB_CHANGED_CAMERA), seq[i].cam);
    }
    CHECK_EQ(tf_builds, 3);
    CHECK_EQ(camera_moves, 1);
    vl_scene s = scene;
    vl_knob_map_scene(&map, &s);
    CHECK_NEAR(s.camera.azimuth_deg, 10, 1e-12);
    CHECK_NEAR(s.transfer.points[1].opacity, 0.5 * 1.05, 1e-12);
}

int main(void)
{
    test_parse();
    test_steps_limits();
    test_accel();
    test_presets_reset();
    test_apply_transfer();
    test_rebuild_only_on_change();
    return check_done("test_knob_map");
}
