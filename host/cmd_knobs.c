/* voxlum knobs: list the HID and GPIO inputs found, print knob events as they come, and
 * (with --scene) render the frame the knob turns lead to under the mapping. */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "cli.h"
#include "knob.h"
#include "knobs_dev.h"
#include "vl_error.h"

#define MAX_SETS 64
#define HID_POLL_MS 5 /* hidapi gives no descriptor to poll on */

/* host/cmd_render.c */
int vl_cli_write_frame(const vl_renderer *r, const vl_scene *s, const char *path);

static volatile sig_atomic_t stop_requested;
static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static void usage(FILE *f)
{
    fprintf(
        f,
        "usage: voxlum knobs --list [--config FILE]\n"
        "       voxlum knobs --monitor [--hid any|VID:PID|usage:PAGE:ID]... [--gpio "
        "CHIP:A,B[,BUTTON]]...\n"
        "                    [--half-step] [--debounce-ms MS] [--active-high|--active-low]\n"
        "                    [--config FILE]\n"
        "                    [--knob KEY=VALUE]... [--count N] [--timeout-ms T] [--trace]\n"
        "                    [--scene SCENE --render IMAGE [--set section.key=value]...]\n"
        "  --list       the HID devices (with the knobs the decoder finds) and GPIO chips present\n"
        "  --monitor    one line per knob event, as it comes:\n"
        "               knob=ID turn=+D|press=B|release=B time=SECONDS src=hid|gpio\n"
        "               lines starting with '#' are notices (attached, detached, ready)\n"
        "  --hid        take HID devices: any dial, one VID:PID (hex), or by usage (hex)\n"
        "  --gpio       a rotary encoder: chip name, path or label, line offsets of A, B, button\n"
        "               (full-step unless --half-step; the button's level at start is taken as\n"
        "               released unless --active-high or --active-low; debounce 5 ms)\n"
        "  --config     a board or knobs file; its [knobs] section (docs/knobs.md)\n"
        "  --knob       one [knobs] line, e.g. --knob knob.0=azimuth_deg\n"
        "  --count N    stop after N events; --timeout-ms T: stop after T ms (exit 3 if the\n"
        "               count was not reached)\n"
        "  --trace      also print the encoder levels fed to the decoder ('# levels ...')\n"
        "  --scene      feed the events to the mapping and, at the end, render the scene under\n"
        "               the parameters reached to --render IMAGE (.png, .ppm, .pgm, .pfm)\n");
}

/* CHIP:A,B[,BUTTON] */
static int parse_gpio(const char *s, vl_knob_encoder *e)
{
    const char *colon = strrchr(s, ':');
    if (!colon || colon == s || (size_t)(colon - s) >= sizeof e->chip)
        return -1;
    int a, b, btn = -1, k = 0;
    char tail;
    int got = sscanf(colon + 1, "%d,%d%n,%d%c", &a, &b, &k, &btn, &tail);
    if (got < 2 || a < 0 || b < 0 || a == b)
        return -1;
    if (got == 2 && colon[1 + k] != 0)
        return -1;
    if (got > 3 || (got == 3 && btn < 0))
        return -1;
    memcpy(e->chip, s, (size_t)(colon - s));
    e->chip[colon - s] = 0;
    e->line_a = a;
    e->line_b = b;
    e->line_button = got == 3 ? btn : -1;
    return 0;
}

static int cmd_list(const vl_knob_config *cfg)
{
    static vl_knobs_hid_info hid[64];
    int n = vl_knobs_hid_list(hid, 64), with_knobs = 0;
    for (int i = 0; i < n; i++) {
        const vl_knobs_hid_info *h = &hid[i];
        printf("hid %s %04x:%04x usage %04x:%04x \"%s\" knobs=%d buttons=%d layout=%s%s%s%s\n",
               h->path, h->vid, h->pid, h->usage_page, h->usage, h->product, h->n_knobs,
               h->n_buttons, vl_hid_layout_name(h->layout),
               h->descriptor_ok || h->layout != VL_HID_LAYOUT_GENERIC ? ""
                                                                      : " (descriptor unreadable)",
               h->controls[0] ? ": " : "", h->controls);
        with_knobs += h->n_knobs > 0;
    }
    vl_knobs_gpio_chip chips[32];
    int m = vl_knobs_gpio_list(chips, 32);
    for (int i = 0; i < m; i++)
        printf("gpio %s [%s] %u lines\n", chips[i].name, chips[i].label, chips[i].n_lines);
    for (int i = 0; i < cfg->n_encoders; i++) {
        const vl_knob_encoder *e = &cfg->encoders[i];
        printf("encoder %d: chip %s lines A=%d B=%d button=%d %s-step knob=%u\n", i, e->chip,
               e->line_a, e->line_b, e->line_button,
               e->steps == VL_QUAD_HALF_STEP ? "half" : "full", e->knob);
    }
    printf("# %d HID device(s), %d with knobs; %d GPIO chip(s)\n", n, with_knobs, m);
    return 0;
}

static void trace_levels(void *ctx, int encoder, unsigned a, unsigned b)
{
    (void)ctx;
    printf("# levels encoder=%d a=%u b=%u\n", encoder, a, b);
    fflush(stdout);
}

static void print_event(const vl_knob_event *e, const char *src)
{
    double t = (double)e->time_us / 1e6;
    if (e->kind == VL_KNOB_TURN)
        printf("knob=%u turn=%+d time=%.6f src=%s\n", e->knob, (int)e->delta, t, src);
    else
        printf("knob=%u %s=%u time=%.6f src=%s\n", e->knob, vl_knob_kind_name(e->kind), e->button,
               t, src);
}

typedef struct {
    vl_knob_config *cfg;
    long count, timeout_ms;
    int trace;
    const char *scene_path, *render_path;
    char **sets;
    int n_sets;
} monitor_opts;

static int render_result(vl_cli_scene *cs, const vl_knob_map *map, const char *out, int builds)
{
    const vl_knob_params *p = &map->p;
    printf("# params opacity_scale=%.17g window_centre=%.17g window_width=%.17g threshold=%.17g "
           "preset=%d azimuth_deg=%.17g elevation_deg=%.17g tf_builds=%d\n",
           p->opacity_scale, p->window_centre, p->window_width, p->threshold, p->preset,
           p->azimuth_deg, p->elevation_deg, builds);
    vl_knob_map_scene(map, &cs->scene);
    vl_renderer *r = NULL;
    int rc = 1;
    if (vl_renderer_create(&r, cs->volume, cs->scene.render.width, cs->scene.render.height) ||
        vl_renderer_prepare(r, &cs->scene)) {
        fprintf(stderr, "voxlum knobs: %s: cannot render the scene under these parameters\n",
                cs->path);
    } else {
        vl_cli_render_frame(r, cs->scene.render.threads);
        rc = vl_cli_write_frame(r, &cs->scene, out);
    }
    vl_renderer_destroy(r);
    return rc;
}

static int cmd_monitor(const monitor_opts *o)
{
    vl_knob_config *cfg = o->cfg;
    static vl_cli_scene cs;
    static vl_knob_map map;
    vl_knobs_hid *hid = NULL;
    vl_knobs_gpio *gpio = NULL;
    int rc = 1, have_scene = 0, builds = 0;
    long seen = 0;
    char err[256] = "";

    if (o->scene_path) {
        if (vl_cli_scene_open(&cs, o->scene_path, o->sets, o->n_sets))
            return 1;
        have_scene = 1;
        vl_knob_map_init(&map, cfg, &cs.scene);
        vl_knob_map_take_changes(&map);
    }
    if (cfg->n_hid == 0 && cfg->n_encoders == 0) {
        vl_knob_hid_match_parse("any", &cfg->hid[0]);
        cfg->n_hid = 1;
    }
    if (cfg->n_hid && vl_knobs_hid_create(&hid, cfg->hid, cfg->n_hid, cfg->hid_rescan_ms)) {
        fprintf(stderr, "voxlum knobs: hidapi cannot start\n");
        goto done;
    }
    if (cfg->n_encoders) {
        int grc = vl_knobs_gpio_create(&gpio, cfg->encoders, cfg->n_encoders, err, sizeof err);
        if (grc) {
            fprintf(stderr, "voxlum knobs: %s\n", err);
            goto done;
        }
        if (o->trace)
            vl_knobs_gpio_set_trace(gpio, trace_levels, NULL);
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    char note[256];
    while (hid && vl_knobs_hid_notice(hid, note, sizeof note))
        printf("# hid %s\n", note);
    printf("# ready hid_matches=%d hid_open=%d encoders=%d\n", cfg->n_hid,
           hid ? vl_knobs_hid_open_count(hid) : 0, cfg->n_encoders);
    fflush(stdout);

    uint64_t start = vl_knobs_now_us();
    int timed_out = 0;
    while (!stop_requested && (o->count <= 0 || seen < o->count)) {
        uint64_t now = vl_knobs_now_us(), wait = UINT64_MAX;
        if (o->timeout_ms > 0 && now - start >= (uint64_t)o->timeout_ms * 1000) {
            timed_out = 1;
            break;
        }
        vl_knob_event ev[64];
        int n_hid = hid ? vl_knobs_hid_poll(hid, now, ev, 64) : 0;
        int n_gpio = gpio ? vl_knobs_gpio_poll(gpio, now, ev + n_hid, 64 - n_hid, &wait) : 0;
        while (hid && vl_knobs_hid_notice(hid, note, sizeof note))
            printf("# hid %s\n", note);
        for (int i = 0; i < n_hid + n_gpio && (o->count <= 0 || seen < o->count); i++) {
            print_event(&ev[i], i < n_hid ? "hid" : "gpio");
            seen++;
            if (have_scene && (vl_knob_map_feed(&map, &ev[i]) & VL_KNOB_CHANGED_TF))
                builds++;
        }
        fflush(stdout);
        if (o->count > 0 && seen >= o->count)
            break;
        int timeout = hid ? HID_POLL_MS : 1000;
        if (wait != UINT64_MAX && wait / 1000 + 1 < (uint64_t)timeout)
            timeout = (int)(wait / 1000) + 1;
        struct pollfd pfd[3 * VL_KNOB_MAX_ENCODERS];
        int fds[3 * VL_KNOB_MAX_ENCODERS];
        int nf = gpio ? vl_knobs_gpio_fds(gpio, fds, 3 * VL_KNOB_MAX_ENCODERS) : 0;
        for (int i = 0; i < nf; i++)
            pfd[i] = (struct pollfd){fds[i], POLLIN, 0};
        if (poll(pfd, (nfds_t)nf, timeout) < 0 && errno != EINTR)
            break;
    }
    printf("# end events=%ld%s\n", seen, timed_out ? " timed-out" : "");
    fflush(stdout);
    rc = timed_out && o->count > 0 && seen < o->count ? 3 : 0;
    if (have_scene && o->render_path && render_result(&cs, &map, o->render_path, builds))
        rc = 1;
done:
    vl_knobs_gpio_destroy(gpio);
    vl_knobs_hid_destroy(hid);
    if (have_scene)
        vl_cli_scene_close(&cs);
    return rc;
}

static int long_arg(const char *opt, const char *s, long lo, long hi, long *out)
{
    char *end;
    long v = strtol(s, &end, 10);
    if (!*s || *end || v < lo || v > hi) {
        fprintf(stderr, "voxlum knobs: %s: '%s' is not %ld..%ld\n", opt, s, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

int vl_cmd_knobs(int argc, char **argv)
{
    static vl_knob_config cfg;
    char err[512];
    int list = 0, monitor = 0, half = 0, active = -1;
    long debounce_ms = -1;
    char *sets[MAX_SETS];
    monitor_opts o = {&cfg, 0, 0, 0, NULL, NULL, sets, 0};
    o.n_sets = vl_cli_collect_sets(argc, argv, sets, MAX_SETS);
    vl_knob_config_defaults(&cfg);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--list")) {
            list = 1;
        } else if (!strcmp(a, "--monitor")) {
            monitor = 1;
        } else if (!strcmp(a, "--trace")) {
            o.trace = 1;
        } else if (!strcmp(a, "--half-step")) {
            half = 1;
        } else if (!strcmp(a, "--active-high")) {
            active = 0;
        } else if (!strcmp(a, "--active-low")) {
            active = 1;
        } else if (!strcmp(a, "--set") && v) {
            i++;
        } else if (!strncmp(a, "--set=", 6)) {
        } else if (!v) {
            fprintf(stderr, "voxlum knobs: unexpected argument '%s'\n", a);
            usage(stderr);
            return 2;
        } else if (!strcmp(a, "--config")) {
            char *text;
            size_t len;
            vl_err why;
            if (vl_cli_load_text(v, "knobs file", &text, &len, &why)) {
                fprintf(stderr, "voxlum knobs: %s\n", why.msg);
                return 1;
            }
            int rc = vl_knob_config_parse(&cfg, text, len, v, err, sizeof err);
            free(text);
            if (rc) {
                fprintf(stderr, "voxlum knobs: %s\n", err);
                return 1;
            }
            i++;
        } else if (!strcmp(a, "--knob")) {
            if (vl_knob_config_set(&cfg, v, err, sizeof err)) {
                fprintf(stderr, "voxlum knobs: %s\n", err);
                return 1;
            }
            i++;
        } else if (!strcmp(a, "--hid")) {
            if (cfg.n_hid >= VL_KNOB_MAX_HID || vl_knob_hid_match_parse(v, &cfg.hid[cfg.n_hid])) {
                fprintf(stderr,
                        "voxlum knobs: --hid: expected any, VID:PID or usage:PAGE:ID, got '%s'\n",
                        v);
                return 1;
            }
            cfg.n_hid++;
            i++;
        } else if (!strcmp(a, "--gpio")) {
            char line[64];
            snprintf(line, sizeof line, "encoder.%d.a=0", cfg.n_encoders);
            if (cfg.n_encoders >= VL_KNOB_MAX_ENCODERS ||
                vl_knob_config_set(&cfg, line, err, sizeof err) ||
                parse_gpio(v, &cfg.encoders[cfg.n_encoders - 1])) {
                fprintf(stderr, "voxlum knobs: --gpio: expected CHIP:A,B[,BUTTON], got '%s'\n", v);
                return 1;
            }
            i++;
        } else if (!strcmp(a, "--count")) {
            if (long_arg(a, argv[++i], 1, 1000000000, &o.count))
                return 1;
        } else if (!strcmp(a, "--timeout-ms")) {
            if (long_arg(a, argv[++i], 0, 1000000000, &o.timeout_ms))
                return 1;
        } else if (!strcmp(a, "--debounce-ms")) {
            if (long_arg(a, argv[++i], 0, 1000, &debounce_ms))
                return 1;
        } else if (!strcmp(a, "--scene")) {
            /* a scene may carry its own mapping in a [knobs] section */
            char *text;
            size_t len;
            o.scene_path = argv[++i];
            vl_err why;
            if (vl_cli_load_text(o.scene_path, "scene", &text, &len, &why)) {
                fprintf(stderr, "voxlum knobs: %s\n", why.msg);
                return 1;
            }
            int rc = vl_knob_config_parse(&cfg, text, len, o.scene_path, err, sizeof err);
            free(text);
            if (rc) {
                fprintf(stderr, "voxlum knobs: %s\n", err);
                return 1;
            }
        } else if (!strcmp(a, "--render")) {
            o.render_path = argv[++i];
        } else {
            fprintf(stderr, "voxlum knobs: unexpected argument '%s'\n", a);
            usage(stderr);
            return 2;
        }
    }
    /* Command-line encoder options apply to every encoder. */
    for (int i = 0; i < cfg.n_encoders; i++) {
        if (half)
            cfg.encoders[i].steps = VL_QUAD_HALF_STEP;
        if (active >= 0)
            cfg.encoders[i].button_active_low = (uint8_t)active;
        if (debounce_ms >= 0)
            cfg.encoders[i].debounce_us = (uint32_t)debounce_ms * 1000;
    }
    if (list == monitor) {
        usage(stderr);
        return 2;
    }
    if (o.render_path && !o.scene_path) {
        fprintf(stderr, "voxlum knobs: --render needs --scene\n");
        return 2;
    }
    return list ? cmd_list(&cfg) : cmd_monitor(&o);
}
