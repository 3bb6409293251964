/* voxlum kiosk: the kiosk loop as a program: a scene, a slice source, knobs, a display;
 * with --events, the desktop simulation of it (timed knob events on a virtual clock). */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "cli.h"
#include "kiosk.h"
#include "knobs_dev.h"
#include "v4l2_util.h"
#include "vl_error.h"

#define MAX_SETS 64

static volatile sig_atomic_t stop_requested;
static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static void usage(FILE *f)
{
    fprintf(f,
        "usage: voxlum kiosk SCENE [--display fbdev:/dev/fbN|file:PATTERN]\n"
        "                    [--source file:PATH[@RATE]|v4l2:/dev/videoN] [--loop]\n"
        "                    [--knobs CONFIG] [--knob KEY=VALUE]... [--events FILE]\n"
        "                    [--frames N] [--seconds S] [--fps F] [--always]\n"
        "                    [--clock real|virtual] [--threads T] [--set section.key=value]...\n"
        "  --display  fbdev:/dev/fb0 (default): the frame buffer, RGB565 or XRGB8888;\n"
        "             file:out/frame-%%04d.png every frame, file:last.png only the last\n"
        "  --source   file:PATH@RATE replays a volume file at RATE slices/s (no @RATE: all at\n"
        "             once; --loop: again and again); v4l2:/dev/videoN captures slices the\n"
        "             size of the scene's volume. Default: the scene's volume, all at once.\n"
        "  --knobs    a board or knobs file, its [knobs] section (docs/knobs.md); the scene's\n"
        "             own [knobs] section is read too; --knob adds one line\n"
        "  --events   timed knob events, one a line: 'T_MS KNOB DELTA' or\n"
        "             'T_MS button KNOB[.B] press|release' (docs/kiosk.md)\n"
        "  --frames N stop after N frame periods; --seconds S: after S seconds\n"
        "  --fps F    frame periods per second (default 30); --always: render every period,\n"
        "             not only when a slice or a parameter changed\n"
        "  --clock    virtual (the default with --events): each period advances the clock by\n"
        "             1/F s without waiting; real (default otherwise): the monotonic clock\n");
}

/* ---- the simulation's event file ---- */

typedef struct {
    vl_knob_event *ev;
    size_t n, next;
} event_script;

static int parse_event_line(const char *line, vl_knob_event *e)
{
    double t_ms;
    char word[16], what[16], tail;
    int delta;
    memset(e, 0, sizeof *e);
    if (sscanf(line, "%lf button %15s %15s %c", &t_ms, word, what, &tail) == 3) {
        unsigned knob, button = 0;
        char dot;
        int got = sscanf(word, "%u%c%u", &knob, &dot, &button);
        if (got != 1 && !(got == 3 && dot == '.'))
            return -1;
        if (knob > 65535 || button > 255 || (strcmp(what, "press") && strcmp(what, "release")))
            return -1;
        e->knob = (uint16_t)knob;
        e->button = (uint8_t)button;
        e->kind = !strcmp(what, "press") ? VL_KNOB_PRESS : VL_KNOB_RELEASE;
    } else {
        unsigned knob;
        if (sscanf(line, "%lf %u %d %c", &t_ms, &knob, &delta, &tail) != 3 || knob > 65535)
            return -1;
        e->knob = (uint16_t)knob;
        e->delta = delta;
        e->kind = VL_KNOB_TURN;
    }
    if (!(t_ms >= 0 && t_ms < 1e12))
        return -1;
    e->time_us = (uint64_t)(t_ms * 1000 + 0.5);
    return 0;
}

static int load_events(const char *path, event_script *s)
{
    char *text;
    size_t len;
    memset(s, 0, sizeof *s);
    if (vl_cli_read_file(path, &text, &len)) {
        fprintf(stderr, "voxlum kiosk: %s: cannot read\n", path);
        return -1;
    }
    size_t cap = 64;
    s->ev = malloc(cap * sizeof *s->ev);
    int lineno = 0, rc = 0;
    for (char *line = text, *nl; line && *line && s->ev; line = nl) {
        nl = strchr(line, '\n');
        if (nl)
            *nl++ = 0;
        lineno++;
        char *hash = strchr(line, '#');
        if (hash)
            *hash = 0;
        if (strspn(line, " \t\r") == strlen(line))
            continue;
        vl_knob_event e;
        if (parse_event_line(line, &e)) {
            fprintf(stderr, "voxlum kiosk: %s:%d: expected 'T_MS KNOB DELTA' or "
                    "'T_MS button KNOB[.B] press|release'\n", path, lineno);
            rc = -1;
            break;
        }
        if (s->n && e.time_us < s->ev[s->n - 1].time_us) {
            fprintf(stderr, "voxlum kiosk: %s:%d: times must not go backwards\n", path, lineno);
            rc = -1;
            break;
        }
        if (s->n == cap) {
            vl_knob_event *ne = realloc(s->ev, 2 * cap * sizeof *ne);
            if (!ne)
                break;
            s->ev = ne;
            cap *= 2;
        }
        s->ev[s->n++] = e;
    }
    free(text);
    if (!s->ev && !rc) {
        fprintf(stderr, "voxlum kiosk: %s: out of memory\n", path);
        rc = -1;
    }
    if (rc) {
        free(s->ev);
        s->ev = NULL;
    }
    return rc;
}

/* ---- options ---- */

typedef struct {
    const char *scene_path, *display, *source, *events;
    long frames;
    double seconds, fps;
    int always, loop, clock;        /* clock: -1 default, 0 real, 1 virtual */
    long threads;
    const char *knob_lines[64];
    int n_knob_lines;
    char **sets;
    int n_sets;
} kiosk_opts;

static int number_arg(const char *opt, const char *s, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (!*s || *end || errno || !(v >= lo && v <= hi)) {
        fprintf(stderr, "voxlum kiosk: %s: '%s' is not a number in %g..%g\n", opt, s, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

static int knob_text(vl_knob_config *cfg, const char *path, int must_exist)
{
    char *text, err[512];
    size_t len;
    if (vl_cli_read_file(path, &text, &len)) {
        if (!must_exist)
            return 0;
        fprintf(stderr, "voxlum kiosk: %s: cannot read\n", path);
        return -1;
    }
    int rc = vl_knob_config_parse(cfg, text, len, path, err, sizeof err);
    free(text);
    if (rc)
        fprintf(stderr, "voxlum kiosk: %s\n", err);
    return rc ? -1 : 0;
}

static int parse_args(int argc, char **argv, kiosk_opts *o, vl_knob_config *kc)
{
    const char *knobs_file = NULL;
    o->display = "fbdev:/dev/fb0";
    o->fps = 30;
    o->clock = -1;
    o->threads = -1;
    vl_knob_config_defaults(kc);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        double d;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 1;
        } else if (!strcmp(a, "--always")) {
            o->always = 1;
        } else if (!strcmp(a, "--loop")) {
            o->loop = 1;
        } else if (!strncmp(a, "--set=", 6)) {
        } else if (a[0] != '-') {
            if (o->scene_path) {
                fprintf(stderr, "voxlum kiosk: unexpected argument '%s'\n", a);
                return -1;
            }
            o->scene_path = a;
        } else if (!v) {
            fprintf(stderr, "voxlum kiosk: %s needs a value (voxlum kiosk --help)\n", a);
            return -1;
        } else {
            i++;
            if (!strcmp(a, "--set")) {
            } else if (!strcmp(a, "--display")) {
                o->display = v;
            } else if (!strcmp(a, "--source")) {
                o->source = v;
            } else if (!strcmp(a, "--events")) {
                o->events = v;
            } else if (!strcmp(a, "--knobs")) {
                knobs_file = v;
            } else if (!strcmp(a, "--knob")) {
                if (o->n_knob_lines == 64) {
                    fprintf(stderr, "voxlum kiosk: --knob: at most 64\n");
                    return -1;
                }
                o->knob_lines[o->n_knob_lines++] = v;
            } else if (!strcmp(a, "--frames")) {
                if (number_arg(a, v, 1, 1e9, &d) || d != (long)d)
                    return -1;
                o->frames = (long)d;
            } else if (!strcmp(a, "--seconds")) {
                if (number_arg(a, v, 0.001, 1e7, &o->seconds))
                    return -1;
            } else if (!strcmp(a, "--fps")) {
                if (number_arg(a, v, 0.01, 1000, &o->fps))
                    return -1;
            } else if (!strcmp(a, "--threads")) {
                if (number_arg(a, v, 0, 256, &d) || d != (long)d)
                    return -1;
                o->threads = (long)d;
            } else if (!strcmp(a, "--clock")) {
                if (strcmp(v, "real") && strcmp(v, "virtual")) {
                    fprintf(stderr, "voxlum kiosk: --clock: expected real or virtual, got '%s'\n", v);
                    return -1;
                }
                o->clock = !strcmp(v, "virtual");
            } else {
                fprintf(stderr, "voxlum kiosk: unexpected argument '%s'\n", a);
                return -1;
            }
        }
    }
    if (!o->scene_path) {
        usage(stderr);
        return -1;
    }
    /* the scene's own [knobs] section first, so a board file and --knob lines override it */
    if (knob_text(kc, o->scene_path, 0) || (knobs_file && knob_text(kc, knobs_file, 1)))
        return -1;
    for (int i = 0; i < o->n_knob_lines; i++) {
        char err[512];
        if (vl_knob_config_set(kc, o->knob_lines[i], err, sizeof err)) {
            fprintf(stderr, "voxlum kiosk: --knob: %s\n", err);
            return -1;
        }
    }
    return 0;
}

/* ---- the parts ---- */

typedef struct {
    vl_scene scene;
    vl_file_source *fs;
    vl_v4l2_source *v4l2;
    vl_slice_inbox *inbox;
    vl_volume *volume;
    vl_display *display;
    vl_kiosk *kiosk;
    event_script events;
} kiosk_run;

static void scene_dir(const char *path, char *dir, size_t len)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        snprintf(dir, len, ".");
    else
        snprintf(dir, len, "%.*s", slash == path ? 1 : (int)(slash - path), path);
}

/* file:PATH[@RATE], or the scene's volume when spec is NULL. */
static int open_file_source(kiosk_run *k, const kiosk_opts *o, const char *spec)
{
    vl_scene_volume sv = k->scene.volume;
    vl_file_source_config fc;
    vl_file_source_config_defaults(&fc);
    fc.loop = o->loop;
    if (spec) {
        const char *at = strrchr(spec, '@');
        size_t n = at ? (size_t)(at - spec) : strlen(spec);
        if (n == 0 || n >= sizeof sv.file) {
            fprintf(stderr, "voxlum kiosk: --source file:%s: expected file:PATH[@RATE]\n", spec);
            return -1;
        }
        memset(&sv, 0, sizeof sv);
        sv.slope = 1;
        memcpy(sv.file, spec, n);
        sv.file[n] = 0;
        if (at && number_arg("--source rate", at + 1, 0, 1e6, &fc.rate_hz))
            return -1;
    } else if (sv.file[0] != '/') {
        char dir[VL_PATH_MAX];
        scene_dir(o->scene_path, dir, sizeof dir);
        if (strlen(dir) + 1 + strlen(k->scene.volume.file) >= sizeof sv.file) {
            fprintf(stderr, "voxlum kiosk: %s: volume path too long\n", o->scene_path);
            return -1;
        }
        size_t dl = strlen(dir);
        memcpy(sv.file, dir, dl);
        sv.file[dl] = '/';
        memcpy(sv.file + dl + 1, k->scene.volume.file, strlen(k->scene.volume.file) + 1);
    }
    vl_err err = {{0}};
    if (vl_file_source_open_volume(&k->fs, &sv, &fc, &err)) {
        fprintf(stderr, "voxlum kiosk: source: %s\n", err.msg);
        return -1;
    }
    vl_file_source_info info = vl_file_source_get_info(k->fs);
    vl_slice_inbox_config ic = {info.dims[0], info.dims[1], info.dims[2], info.type, 0};
    /* the value map `voxlum render` takes for the same file, so the pixels agree */
    vl_value_map map = vl_value_map_for_range(info.type, info.data_min, info.data_max);
    if (vl_slice_inbox_create(&k->inbox, &ic) ||
        vl_volume_create(&k->volume, info.dims, info.spacing, map)) {
        fprintf(stderr, "voxlum kiosk: cannot hold a %ux%ux%u volume\n", info.dims[0],
                info.dims[1], info.dims[2]);
        return -1;
    }
    return 0;
}

/* v4l2:/dev/videoN: slices the size of the scene's volume, which gives the spacing too. */
static int open_v4l2_source(kiosk_run *k, const kiosk_opts *o, const char *device)
{
    char dir[VL_PATH_MAX], err[8192];
    vl_err e = {{0}};
    vl_raw_volume raw;
    scene_dir(o->scene_path, dir, sizeof dir);
    if (vl_volume_file_load(&k->scene.volume, dir, &raw, &e)) {
        fprintf(stderr, "voxlum kiosk: the scene's volume gives the slice size: %s\n", e.msg);
        return -1;
    }
    uint32_t dims[3] = {raw.dims[0], raw.dims[1], raw.dims[2]};
    double spacing[3] = {raw.spacing[0], raw.spacing[1], raw.spacing[2]};
    vl_raw_volume_free(&raw);
    vl_v4l2_config vc;
    vl_v4l2_config_defaults(&vc);
    vc.device = device;
    vc.width = dims[0];
    vc.height = dims[1];
    vc.depth = dims[2];
    /* the format is known only after negotiation: remake the inbox for 16-bit formats */
    vl_slice_inbox_config ic = {dims[0], dims[1], dims[2], VL_U8, 0};
    if (vl_slice_inbox_create(&k->inbox, &ic) ||
        vl_v4l2_source_create(&k->v4l2, &vc, k->inbox, err, sizeof err)) {
        fprintf(stderr, "voxlum kiosk: source: %s\n", k->inbox ? err : "out of memory");
        return -1;
    }
    vc.fourcc = vl_v4l2_source_fourcc(k->v4l2);
    if (vl_v4l2_usable_bpp(vc.fourcc) == 2) {
        vl_v4l2_source_destroy(k->v4l2);
        vl_slice_inbox_destroy(k->inbox);
        k->v4l2 = NULL;
        k->inbox = NULL;
        ic.type = VL_U16;
        if (vl_slice_inbox_create(&k->inbox, &ic) ||
            vl_v4l2_source_create(&k->v4l2, &vc, k->inbox, err, sizeof err)) {
            fprintf(stderr, "voxlum kiosk: source: %s\n", k->inbox ? err : "out of memory");
            return -1;
        }
    }
    if (vl_volume_create(&k->volume, dims, spacing, vl_value_map_for_type(ic.type))) {
        fprintf(stderr, "voxlum kiosk: cannot hold a %ux%ux%u volume\n", dims[0], dims[1], dims[2]);
        return -1;
    }
    return 0;
}

static int open_source(kiosk_run *k, const kiosk_opts *o)
{
    if (!o->source)
        return open_file_source(k, o, NULL);
    if (!strncmp(o->source, "file:", 5) && o->source[5])
        return open_file_source(k, o, o->source + 5);
    if (!strncmp(o->source, "v4l2:", 5) && o->source[5])
        return open_v4l2_source(k, o, o->source + 5);
    fprintf(stderr, "voxlum kiosk: source '%s': expected file:PATH[@RATE] or v4l2:/dev/videoN\n",
            o->source);
    return -1;
}

static void close_run(kiosk_run *k)
{
    vl_kiosk_destroy(k->kiosk);
    vl_display_close(k->display);
    vl_v4l2_source_destroy(k->v4l2);
    vl_file_source_close(k->fs);
    vl_slice_inbox_destroy(k->inbox);
    vl_volume_destroy(k->volume);
    free(k->events.ev);
}

static void report(const kiosk_run *k, double wall_s)
{
    vl_kiosk_counters c = vl_kiosk_get_counters(k->kiosk);
    vl_slice_inbox_counters ic = vl_slice_inbox_get_counters(k->inbox);
    const vl_knob_params *p = vl_kiosk_params(k->kiosk);
    double lat_mean = ic.latency_count ? (double)ic.latency_sum_us / (double)ic.latency_count / 1e3 : 0;
    printf("kiosk frames=%llu frames_skipped=%llu steps=%llu seconds=%.3f fps=%.2f "
           "render_ms_mean=%.2f render_ms_max=%.2f\n",
           (unsigned long long)c.frames, (unsigned long long)c.frames_skipped,
           (unsigned long long)c.steps, wall_s, wall_s > 0 ? (double)c.frames / wall_s : 0,
           c.frames ? (double)c.render_us_sum / (double)c.frames / 1e3 : 0,
           (double)c.render_us_max / 1e3);
    printf("kiosk slices_shown=%llu received=%llu committed=%llu dropped=%llu "
           "latency_ms_min=%.2f latency_ms_mean=%.2f latency_ms_max=%.2f\n",
           (unsigned long long)c.slices_shown, (unsigned long long)ic.received,
           (unsigned long long)ic.committed, (unsigned long long)ic.dropped,
           ic.latency_count ? (double)ic.latency_min_us / 1e3 : 0, lat_mean,
           (double)ic.latency_max_us / 1e3);
    printf("kiosk knob_events=%llu param_changes=%llu display_errors=%llu\n",
           (unsigned long long)c.knob_events, (unsigned long long)c.param_changes,
           (unsigned long long)c.display_errors);
    printf("kiosk params opacity_scale=%.17g window_centre=%.17g window_width=%.17g "
           "threshold=%.17g preset=%d azimuth_deg=%.17g elevation_deg=%.17g\n",
           p->opacity_scale, p->window_centre, p->window_width, p->threshold, p->preset,
           p->azimuth_deg, p->elevation_deg);
}

static void sleep_until(uint64_t t_us)
{
    uint64_t now = vl_fw_now_us();
    if (t_us <= now)
        return;
    struct timespec ts = {(time_t)((t_us - now) / 1000000), (long)((t_us - now) % 1000000) * 1000};
    nanosleep(&ts, NULL);
}

static void run_loop(kiosk_run *k, const kiosk_opts *o, int virtual_clock)
{
    uint64_t period_us = (uint64_t)(1e6 / o->fps + 0.5), start = vl_fw_now_us();
    uint64_t limit_us = o->seconds > 0 ? (uint64_t)(o->seconds * 1e6) : UINT64_MAX;
    for (long frame = 0; !stop_requested && (o->frames <= 0 || frame < o->frames); frame++) {
        uint64_t t = virtual_clock ? (uint64_t)frame * period_us : vl_fw_now_us() - start;
        if (t >= limit_us)
            break;
        /* the events due by now, stamped on the loop's clock */
        event_script *s = &k->events;
        size_t first = s->next;
        while (s->next < s->n && s->ev[s->next].time_us <= t)
            s->ev[s->next++].time_us += start;
        vl_kiosk_step(k->kiosk, start + t, s->ev + first, (int)(s->next - first));
        if (!virtual_clock)
            sleep_until(start + (uint64_t)(frame + 1) * period_us);
    }
}

int vl_cmd_kiosk(int argc, char **argv)
{
    static vl_knob_config kc;
    static kiosk_run k;
    char *sets[MAX_SETS], err[512];
    kiosk_opts o;
    memset(&o, 0, sizeof o);
    memset(&k, 0, sizeof k);
    o.sets = sets;
    o.n_sets = vl_cli_collect_sets(argc, argv, sets, MAX_SETS);
    int rc = parse_args(argc, argv, &o, &kc);
    if (rc)
        return rc > 0 ? 0 : 2;
    vl_err e = {{0}};
    if (vl_scene_load(o.scene_path, &k.scene, &e)) {
        fprintf(stderr, "voxlum kiosk: %s\n", e.msg);
        return 1;
    }
    for (int i = 0; i < o.n_sets; i++)
        if (vl_scene_override(&k.scene, sets[i], &e)) {
            fprintf(stderr, "voxlum kiosk: %s\n", e.msg);
            return 1;
        }
    rc = 1;
    if (o.events && load_events(o.events, &k.events))
        goto done;
    if (vl_display_open(&k.display, o.display, k.scene.render.width, k.scene.render.height,
                        k.scene.render.format, err, sizeof err)) {
        fprintf(stderr, "voxlum kiosk: %s\n", err);
        goto done;
    }
    if (open_source(&k, &o))
        goto done;
    vl_kiosk_config cfg;
    vl_kiosk_config_defaults(&cfg);
    cfg.always_render = o.always;
    if (o.threads >= 0)
        cfg.threads = (uint32_t)o.threads;
    vl_kiosk_parts parts = {&k.scene, k.volume, k.inbox, k.fs, k.v4l2, k.display, &kc};
    if (vl_kiosk_create(&k.kiosk, &cfg, &parts, err, sizeof err)) {
        fprintf(stderr, "voxlum kiosk: %s\n", err);
        goto done;
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    int virtual_clock = o.clock >= 0 ? o.clock : o.events != NULL;
    double t0 = vl_cli_now_ms();
    run_loop(&k, &o, virtual_clock);
    report(&k, (vl_cli_now_ms() - t0) / 1e3);
    rc = 0;
done:
    close_run(&k);
    return rc;
}
