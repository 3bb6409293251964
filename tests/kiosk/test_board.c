/* The board file parser: every key of the contract read into its field, [knobs] handed to
 * the knob configuration, and every kind of mistake an error naming file, line and key. */
#include <stdio.h>
#include <string.h>
#include "board.h"
#include "vl_error.h"

static int fails;
#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fails++;                                                                               \
            printf("FAIL %s:%d: ", __FILE__, __LINE__);                                            \
            printf(__VA_ARGS__);                                                                   \
            printf("\n");                                                                          \
        }                                                                                          \
    } while (0)

static const char full[] = "# a board\n"
                           "[board]\n"
                           "name = rpi-zero2w\n"
                           "cpu = cortex-a53\n"
                           "memory_mb = 512\n"
                           "[display]\n"
                           "device = drm:/dev/dri/card1   # the second card\n"
                           "connector = HDMI-A-1\n"
                           "mode = 800x480\n"
                           "fit = letterbox\n"
                           "render_width = 400\n"
                           "render_height = 240\n"
                           "[render]\n"
                           "tile = 16\n"
                           "threads = 3\n"
                           "format = rgb565\n"
                           "[kiosk]\n"
                           "frame_budget_ms = 80\n"
                           "idle_ms = 300\n"
                           "overlay = off\n"
                           "overlay_seconds = 1.5\n"
                           "[source]\n"
                           "device = v4l2:/dev/video2\n"
                           "pixel_format = Y16\n"
                           "input = 1\n"
                           "marker = on\n"
                           "[knobs]\n"
                           "knob.0 = opacity_scale\n";

static int parse(const char *text, vl_board *b, vl_knob_config *k, char *err, size_t len)
{
    vl_board_defaults(b);
    vl_knob_config_defaults(k);
    return vl_board_parse(b, k, text, strlen(text), "b.conf", err, len);
}

/* A bad file: the error is VL_ERR_FORMAT and its message holds every word in want. */
static void refuses(const char *text, const char *want1, const char *want2)
{
    static vl_board b;
    static vl_knob_config k;
    char err[512];
    int rc = parse(text, &b, &k, err, sizeof err);
    CHECK(rc == VL_ERR_FORMAT, "'%s' accepted (rc %d)", text, rc);
    CHECK(strstr(err, want1) && (!want2 || strstr(err, want2)),
          "'%s': message '%s' lacks '%s'/'%s'", text, err, want1, want2 ? want2 : "");
}

/* --source v4l2:PATH,OPT=VALUE...: parsed without a device, over what the board gave. */
static void source_options(void)
{
    static vl_board b;
    char dev[64];
    vl_err e = {{0}};
    vl_board_defaults(&b);
    snprintf(b.input, sizeof b.input, "0");
    int rc = vl_board_source_options(&b, "/dev/video0", dev, sizeof dev, &e);
    CHECK(rc == 0 && !strcmp(dev, "/dev/video0") && !strcmp(b.input, "0") && !b.marker &&
              b.n_ctrls == 0,
          "no options: rc %d '%s' %s", rc, dev, e.msg);
    rc = vl_board_source_options(
        &b, "/dev/video3,input=1,format=GREY,marker=on,ctrl=brightness=100,ctrl=contrast=7", dev,
        sizeof dev, &e);
    CHECK(rc == 0 && !strcmp(dev, "/dev/video3"), "options: rc %d '%s' %s", rc, dev, e.msg);
    CHECK(!strcmp(b.input, "1") && b.marker == 1 &&
              b.pixel_fourcc == ('G' | 'R' << 8 | 'E' << 16 | (uint32_t)'Y' << 24),
          "input '%s' marker %d fourcc %08x", b.input, b.marker, b.pixel_fourcc);
    CHECK(b.n_ctrls == 2 && !strcmp(b.ctrls[0], "brightness=100") &&
              !strcmp(b.ctrls[1], "contrast=7"),
          "ctrls: %u", b.n_ctrls);
    rc = vl_board_source_options(&b, "/dev/video0,pixel_format=Y16,marker=off", dev, sizeof dev,
                                 &e);
    CHECK(rc == 0 && !b.marker &&
              b.pixel_fourcc == ('Y' | '1' << 8 | '6' << 16 | (uint32_t)' ' << 24),
          "pixel_format: %s", e.msg);

    /* Each bad option: an error naming it, one line, and the board as it was. */
    static const struct {
        const char *spec, *want;
    } bad[] = {
        {"/dev/video0,marker=maybe", "--source: marker: expected on or off, got 'maybe'"},
        {"/dev/video0,format=YUYV", "--source: format: expected auto, GREY, Y10, Y12 or Y16"},
        {"/dev/video0,colour=red", "--source: unknown option 'colour'"},
        {"/dev/video0,input", "--source: option 'input': expected"},
        {"/dev/video0,,marker=on", "--source: option '': expected"},
        {"/dev/video0,ctrl=gain", "--source: ctrl: 'gain': expected NAME=VALUE"},
        {"/dev/video0,device=/dev/video1", "--source: option 'device'"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        static vl_board before;
        memcpy(&before, &b, sizeof b);
        rc = vl_board_source_options(&b, bad[i].spec, dev, sizeof dev, &e);
        CHECK(rc < 0 && strstr(e.msg, bad[i].want) && !strchr(e.msg, '\n'),
              "'%s': rc %d, '%s' lacks '%s'", bad[i].spec, rc, e.msg, bad[i].want);
        CHECK(!memcmp(&before, &b, sizeof b), "'%s' changed the board", bad[i].spec);
    }
    /* the ninth control is one too many */
    vl_board_defaults(&b);
    char many[600] = "/dev/video0";
    for (int i = 0; i < VL_BOARD_MAX_CTRLS + 1; i++)
        snprintf(many + strlen(many), sizeof many - strlen(many), ",ctrl=c%d=1", i);
    rc = vl_board_source_options(&b, many, dev, sizeof dev, &e);
    CHECK(rc < 0 && strstr(e.msg, "at most 8 controls") && b.n_ctrls == 0, "nine controls: '%s'",
          e.msg);
}

int main(void)
{
    static vl_board b;
    static vl_knob_config k;
    char err[512];
    int rc = parse(full, &b, &k, err, sizeof err);
    CHECK(rc == 0, "the full board file: %s", err);
    CHECK(!strcmp(b.name, "rpi-zero2w") && !strcmp(b.cpu, "cortex-a53") && b.memory_mb == 512,
          "[board]");
    CHECK(!strcmp(b.display_device, "drm:/dev/dri/card1"), "device '%s'", b.display_device);
    CHECK(!strcmp(b.connector, "HDMI-A-1") && b.mode_width == 800 && b.mode_height == 480,
          "connector, mode");
    CHECK(b.fit == VL_FIT_LETTERBOX && b.render_width == 400 && b.render_height == 240,
          "fit, size");
    CHECK(b.has_tile && b.tile == 16 && b.has_threads && b.threads == 3 && b.has_format &&
              b.format == VL_RGB565,
          "[render]");
    CHECK(b.has_frame_budget && b.frame_budget_ms == 80 && b.has_idle && b.idle_ms == 300 &&
              b.has_overlay && b.overlay == 0 && b.has_overlay_seconds && b.overlay_seconds == 1.5,
          "[kiosk]");
    CHECK(!strcmp(b.source_device, "v4l2:/dev/video2") && !strcmp(b.input, "1") && b.marker == 1,
          "[source]");
    CHECK(b.pixel_fourcc == ('Y' | '1' << 8 | '6' << 16 | (uint32_t)' ' << 24), "Y16 fourcc %08x",
          b.pixel_fourcc);
    CHECK(k.n_turns == 1 && k.turns[0].knob == 0 && k.turns[0].param == VL_PARAM_OPACITY_SCALE,
          "[knobs] reached the knob configuration");

    /* defaults: an empty file gives nothing and leaves every has_* clear */
    rc = parse("", &b, &k, err, sizeof err);
    CHECK(rc == 0 && !b.has_tile && !b.has_format && !b.has_frame_budget &&
              b.fit == VL_FIT_INTEGER && !strcmp(b.connector, "auto") && !b.display_device[0] &&
              b.pixel_fourcc == 0,
          "empty file: %s", err);
    rc = parse("[display]\nmode = auto\ndevice = sdl\n[source]\npixel_format = auto\n", &b, &k, err,
               sizeof err);
    CHECK(rc == 0 && b.mode_width == 0 && !strcmp(b.display_device, "sdl"), "auto values: %s", err);

    refuses("[board]\nname = x\n[screen]\n", "b.conf:3:", "[screen]");
    refuses("[display]\n\nfit = stretch\n", "b.conf:3:", "fit");
    refuses("[display]\nmodes = 800x480\n", "b.conf:2:", "'modes'");
    refuses("[display]\nmode = 800x\n", "b.conf:2:", "mode");
    refuses("[display]\nmode = 0x480\n", "b.conf:2:", "mode");
    refuses("[display]\ndevice = hdmi\n", "b.conf:2:", "device");
    refuses("[render]\nformat = rgb555\n", "b.conf:2:", "format");
    refuses("[render]\ntile = 0\n", "b.conf:2:", "tile");
    refuses("[render]\nthreads = -1\n", "b.conf:2:", "threads");
    refuses("[kiosk]\nframe_budget_ms = fast\n", "b.conf:2:", "frame_budget_ms");
    refuses("[kiosk]\noverlay = yes\n", "b.conf:2:", "overlay");
    refuses("[source]\npixel_format = YUYV\n", "b.conf:2:", "pixel_format");
    refuses("[source]\ndevice = /dev/video0\n", "b.conf:2:", "device");
    refuses("name = x\n", "b.conf:1:", "before any section");
    refuses("[board]\nname\n", "b.conf:2:", "key = value");
    refuses("[board]\nname = x\n[knobs]\nknob.0 = loudness\n", "b.conf:4", NULL);
    refuses("[source]\nctrl = brightness\n", "b.conf:2:", "[source] ctrl");
    refuses("[display]\nmode = 800x480\nmode\n", "b.conf:3:", "key = value");

    /* The same key table from --set: the value lands, a bad one names its key. */
    vl_board_defaults(&b);
    vl_err e = {{0}};
    CHECK(vl_board_set(&b, "kiosk", "frame_budget_ms", "50", &e) == 0 && b.has_frame_budget &&
              b.frame_budget_ms == 50,
          "--set kiosk.frame_budget_ms: %s", e.msg);
    CHECK(vl_board_set(&b, "display", "fit", "stretch", &e) == VL_ERR_FORMAT &&
              strstr(e.msg, "--set: [display] fit: ") && strstr(e.msg, "stretch"),
          "--set display.fit=stretch: '%s'", e.msg);
    CHECK(vl_board_set(&b, "kiosk", "budget", "5", &e) == VL_ERR_FORMAT &&
              strstr(e.msg, "unknown key 'budget'"),
          "--set kiosk.budget: '%s'", e.msg);

    source_options();
    printf("%d failure(s)\n", fails);
    return fails != 0;
}
